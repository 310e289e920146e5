// Data-parallel training over c10d + Gloo on loopback (docs/distributed.md): identical
// parameters on ranks fed different data, world size 1 = a plain run, the averaged gradient,
// resume, and a dead or missing rank stopping the others within the timeout.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "checkpoint.h"
#include "process_group.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"

namespace sacrwb::experiment {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A port the kernel says is free now, so tests that ctest runs side by side never meet on
// one store.
int test_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "dist_" + name;
  fs::remove_all(dir);
  return dir;
}

// Short episodes with small networks; the risk predictor trains from a few sequences.
std::vector<std::string> tiny_training(const std::string& out, int episodes) {
  return {"train", "--out",
          out,     "--quiet",
          "--set", "episode.steps=80",
          "--set", "train.episodes=" + std::to_string(episodes),
          "--set", "train.checkpoint_every=1",
          "--set", "sac.hidden=32",
          "--set", "sac.batch=32",
          "--set", "sac.replay_capacity=20000",
          "--set", "sac.warmup_steps=40",
          "--set", "sac.updates_per_step=0.5",
          "--set", "risk.d_model=16",
          "--set", "risk.ffn=32",
          "--set", "risk.heads=2",
          "--set", "risk.batch=16",
          "--set", "risk.min_per_buffer=2",
          "--set", "risk.train_every=10",
          "--set", "risk.batches=2"};
}

// Starts the sacrwb binary with `args` (and `env` entries NAME=VALUE), output into `log`.
pid_t start(const std::vector<std::string>& args, const std::string& log,
            const std::vector<std::string>& env = {}) {
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(SACRWB_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(SACRWB_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run(const std::vector<std::string>& args, const std::string& log) {
  return wait_exit(start(args, log));
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every tensor of archive `a` and its sub-archives, by path.
void collect(torch::serialize::InputArchive& a, const std::string& prefix,
             std::vector<std::pair<std::string, torch::Tensor>>& out) {
  for (const auto& name : a.keys()) {
    torch::Tensor t;
    torch::serialize::InputArchive sub;
    if (a.try_read(name, t))
      out.push_back({prefix + "/" + name, t});
    else if (a.try_read(name, sub))
      collect(sub, prefix + "/" + name, out);
  }
}

std::vector<std::pair<std::string, torch::Tensor>> tensors(const std::string& path,
                                                           const std::string& outer,
                                                           const std::vector<std::string>& keys) {
  torch::serialize::InputArchive in, sub;
  load_archive(in, path);
  in.read(outer, sub);
  std::vector<std::pair<std::string, torch::Tensor>> out;
  for (const auto& k : keys) {
    torch::serialize::InputArchive a;
    sub.read(k, a);
    collect(a, outer + "/" + k, out);
  }
  return out;
}

std::vector<std::pair<std::string, torch::Tensor>> learned_parameters(const std::string& ckpt) {
  auto p = tensors(ckpt, "sac", {"actor", "critic", "target"});
  auto r = tensors(ckpt, "risk", {"model"});
  p.insert(p.end(), r.begin(), r.end());
  torch::serialize::InputArchive in, sac;
  load_archive(in, ckpt);
  in.read("sac", sac);
  torch::Tensor log_alpha;
  sac.read("log_alpha", log_alpha);
  p.push_back({"sac/log_alpha", log_alpha});
  return p;
}

void expect_bit_identical(const std::string& a, const std::string& b) {
  const auto pa = learned_parameters(a), pb = learned_parameters(b);
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_GT(pa.size(), 10u);
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa[i].first, pb[i].first);
    EXPECT_TRUE(torch::equal(pa[i].second, pb[i].second)) << pa[i].first;
  }
}

std::string column(const std::string& dir, const std::string& name, std::size_t row) {
  const CsvTable t = read_csv(dir + "/metrics.csv");
  for (std::size_t c = 0; c < t.header.size(); ++c)
    if (t.header[c] == name) return t.rows.at(row)[c];
  return "";
}

TEST(Distributed, TwoRanksOnDifferentDataEndWithBitIdenticalParametersAndResume) {
  const std::string dir = fresh_dir("two");
  std::vector<std::string> args = {
      "launch", "--nproc", "2", "--master-port", std::to_string(test_port()), "--"};
  for (const auto& a : tiny_training(dir, 2)) args.push_back(a);
  ASSERT_EQ(run(args, dir + ".log"), 0) << read_text(dir + ".log");
  const std::string r0 = dir + "/checkpoint.pt", r1 = dir + "/checkpoint.rank1.pt";
  expect_bit_identical(r0, r1);
  // ... although the ranks saw different traffic: their replays differ.
  torch::serialize::InputArchive a, b, sa, sb, ra, rb;
  load_archive(a, r0);
  load_archive(b, r1);
  a.read("sac", sa);
  b.read("sac", sb);
  sa.read("replay", ra);
  sb.read("replay", rb);
  torch::Tensor oa, ob;
  ra.read("obs", oa);
  rb.read("obs", ob);
  EXPECT_FALSE(torch::equal(oa, ob));
  EXPECT_GT(std::stod(column(dir, "updates", 1)), 0.0);

  // Resume the distributed run for one more episode: still identical on both ranks.
  args = {"launch", "--nproc", "2", "--master-port", std::to_string(test_port()), "--"};
  for (const auto& x : tiny_training(dir, 3)) args.push_back(x);
  args.push_back("--resume");
  ASSERT_EQ(run(args, dir + ".resume.log"), 0) << read_text(dir + ".resume.log");
  EXPECT_EQ(read_csv(dir + "/metrics.csv").rows.size(), 3u);
  EXPECT_FALSE(column(dir, "risk_loss", 2).empty());  // the risk predictor trained as well
  expect_bit_identical(r0, r1);
  // A resume with another world size is refused.
  std::vector<std::string> one = tiny_training(dir, 4);
  one.push_back("--resume");
  EXPECT_NE(run(one, dir + ".one.log"), 0);
  EXPECT_NE(read_text(dir + ".one.log").find("same world size"), std::string::npos)
      << read_text(dir + ".one.log");
}

TEST(Distributed, WorldSizeOneIsAPlainRun) {
  const std::string plain = fresh_dir("plain"), one = fresh_dir("one");
  ASSERT_EQ(run(tiny_training(plain, 2), plain + ".log"), 0) << read_text(plain + ".log");
  std::vector<std::string> args = tiny_training(one, 2);
  for (const auto& x : {"--world-size", "1", "--rank", "0", "--master"}) args.push_back(x);
  args.push_back("127.0.0.1:" + std::to_string(test_port()));
  ASSERT_EQ(run(args, one + ".log"), 0) << read_text(one + ".log");
  expect_bit_identical(plain + "/checkpoint.pt", one + "/checkpoint.pt");
  const CsvTable a = read_csv(plain + "/metrics.csv"), b = read_csv(one + "/metrics.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t r = 0; r < a.rows.size(); ++r)
    for (std::size_t c = 0; c < a.header.size(); ++c)
      if (a.header[c] != "wall_s" && a.header[c] != "steps_per_s") {
        EXPECT_EQ(a.rows[r][c], b.rows[r][c]) << a.header[c] << " row " << r;
      }
}

// Two ranks in threads of this process, each with its own batch: after average_gradients
// every rank holds the mean of the two gradients, and broadcast gives rank 0's weights.
TEST(Distributed, AveragedGradientIsTheMeanOfThePerRankGradients) {
  auto make_net = [](float w0) {
    torch::nn::Linear net(3, 2);
    torch::NoGradGuard no_grad;
    net->weight.copy_(torch::tensor({{w0, 0.5f, -1.0f}, {0.25f, 2.0f, 1.5f}}));
    net->bias.copy_(torch::tensor({0.1f, -0.2f}));
    return net;
  };
  const torch::Tensor x[2] = {torch::tensor({{1.0f, 2.0f, 3.0f}, {0.5f, -1.0f, 2.0f}}),
                              torch::tensor({{-2.0f, 0.0f, 1.0f}, {4.0f, 1.0f, -3.0f}})};
  const torch::Tensor y[2] = {torch::tensor({{1.0f, 0.0f}, {0.0f, 1.0f}}),
                              torch::tensor({{2.0f, -1.0f}, {0.5f, 0.5f}})};
  auto grads_of = [&](torch::nn::Linear& net, int r) {
    net->zero_grad();
    torch::mse_loss(net->forward(x[r]), y[r]).backward();
  };
  // The expected mean, computed locally.
  torch::Tensor expected_w, expected_b;
  {
    torch::nn::Linear n0 = make_net(1.0f), n1 = make_net(1.0f);
    grads_of(n0, 0);
    grads_of(n1, 1);
    expected_w = (n0->weight.grad() + n1->weight.grad()) / 2.0;
    expected_b = (n0->bias.grad() + n1->bias.grad()) / 2.0;
    EXPECT_FALSE(torch::allclose(n0->weight.grad(), n1->weight.grad()));  // really different
  }
  torch::Tensor got_w[2], got_b[2], weights[2];
  const int port = test_port();
  auto rank_main = [&](int r) {
    DistributedOptions o;
    o.enabled = true;
    o.rank = r;
    o.world_size = 2;
    o.master_port = port;
    o.timeout_s = 30;
    ProcessGroup group(o);
    torch::nn::Linear net = make_net(1.0f);
    grads_of(net, r);
    group.average_gradients(net->parameters());
    got_w[r] = net->weight.grad().clone();
    got_b[r] = net->bias.grad().clone();
    torch::nn::Linear other = make_net(r == 0 ? 7.0f : -3.0f);
    group.broadcast_from_rank0(other->parameters());
    weights[r] = other->weight.detach().clone();
    std::vector<double> v{static_cast<double>(r + 1)};
    group.sum(v);
    EXPECT_EQ(v[0], 3.0);
    EXPECT_EQ(group.all(r == 0), false);
    EXPECT_EQ(group.all(true), true);
  };
  std::thread t1(rank_main, 1);
  rank_main(0);
  t1.join();
  for (int r = 0; r < 2; ++r) {
    EXPECT_TRUE(torch::allclose(got_w[r], expected_w, 0.0, 1e-7)) << r;
    EXPECT_TRUE(torch::allclose(got_b[r], expected_b, 0.0, 1e-7)) << r;
    EXPECT_EQ(weights[r][0][0].item<float>(), 7.0f) << r;
  }
  EXPECT_TRUE(torch::equal(got_w[0], got_w[1]));
}

// Rank 1 dies (SIGKILL: its sockets close) or stalls (SIGSTOP: it stays connected and silent);
// rank 0 must exit non-zero, at the latest when the process group's timeout expires.
struct PeerFailure {
  bool trained = false;  // rank 0 logged an episode before rank 1 failed
  int rank0_exit = 0;
  double rank0_took_s = 0;  // from rank 1's failure to rank 0's exit
  std::string rank0_log;
};

PeerFailure fail_rank1(int signal, int port, double timeout_s) {
  const std::string dir = fresh_dir("peer" + std::to_string(signal));
  const std::string master = "127.0.0.1:" + std::to_string(port);
  auto rank_args = [&](int r) {
    std::vector<std::string> a = tiny_training(dir, 1000);
    a.insert(a.end(), {"--world-size", "2", "--dist-timeout", std::to_string(timeout_s), "--master",
                       master, "--rank", std::to_string(r)});
    return a;
  };
  const pid_t r0 = start(rank_args(0), dir + ".r0.log");
  const pid_t r1 = start(rank_args(1), dir + ".r1.log");
  auto logged = [&] {
    try {
      return !read_csv(dir + "/metrics.csv").rows.empty();
    } catch (const Error&) {
      return false;  // not written yet
    }
  };
  // Both ranks train (rank 0 has logged an episode), then rank 1 fails without a word.
  const auto begin = Clock::now();
  while (!logged() && Clock::now() - begin < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  PeerFailure out;
  out.trained = logged();
  kill(r1, signal);
  const auto failed = Clock::now();
  out.rank0_exit = wait_exit(r0);
  out.rank0_took_s = std::chrono::duration<double>(Clock::now() - failed).count();
  kill(r1, SIGKILL);
  wait_exit(r1);
  out.rank0_log = read_text(dir + ".r0.log");
  return out;
}

TEST(Distributed, KilledRankMakesTheOtherExitWithinTheTimeout) {
  const PeerFailure f = fail_rank1(SIGKILL, test_port(), 20.0);
  EXPECT_TRUE(f.trained) << f.rank0_log;
  EXPECT_NE(f.rank0_exit, 0);
  EXPECT_LT(f.rank0_took_s, 20.0 + 10.0);
  EXPECT_NE(f.rank0_log.find("rank 0 of 2"), std::string::npos) << f.rank0_log;
}

TEST(Distributed, StalledRankMakesTheOtherExitWithinTheTimeout) {
  const PeerFailure f = fail_rank1(SIGSTOP, test_port(), 5.0);
  EXPECT_TRUE(f.trained) << f.rank0_log;
  EXPECT_NE(f.rank0_exit, 0);
  EXPECT_LT(f.rank0_took_s, 5.0 + 10.0);
  EXPECT_NE(f.rank0_log.find("did not answer within 5 s"), std::string::npos) << f.rank0_log;
}

TEST(Distributed, MissingRankFailsToJoinWithinTheTimeout) {
  const std::string dir = fresh_dir("alone");
  std::vector<std::string> a = tiny_training(dir, 2);
  for (const auto& x : {"--world-size", "2", "--rank", "1", "--dist-timeout", "3", "--master"})
    a.push_back(x);
  a.push_back("127.0.0.1:" + std::to_string(test_port()));
  const auto begin = Clock::now();
  const int code = run(a, dir + ".log");
  const double took = std::chrono::duration<double>(Clock::now() - begin).count();
  EXPECT_NE(code, 0);
  EXPECT_LT(took, 3.0 + 15.0);
  const std::string log = read_text(dir + ".log");
  EXPECT_NE(log.find("cannot reach the rendezvous store"), std::string::npos) << log;
}

TEST(Distributed, BadOptionsAreUsageErrors) {
  const std::string dir = fresh_dir("bad");
  std::vector<std::string> a = tiny_training(dir, 1);
  for (const auto& x : {"--world-size", "2", "--rank", "2"}) a.push_back(x);
  EXPECT_EQ(run(a, dir + ".log"), 2);
  EXPECT_NE(read_text(dir + ".log").find("outside [0, 1]"), std::string::npos);
  EXPECT_EQ(run({"launch", "--nproc", "2", "--", "eval", "--controller", "fcfs"}, dir + ".l.log"),
            2);
  EXPECT_NE(read_text(dir + ".l.log").find("allowed: train"), std::string::npos);
}

}  // namespace
}  // namespace sacrwb::experiment
