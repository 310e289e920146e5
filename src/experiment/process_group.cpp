#include "process_group.h"

#include <chrono>
#include <cstdlib>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include "sacrwb/core/error.h"

namespace sacrwb::experiment {
namespace {

std::chrono::milliseconds millis(double seconds) {
  return std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000.0));
}

bool loopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1";
}

}  // namespace

struct ProcessGroup::Impl {
  DistributedOptions options;
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;

  [[noreturn]] void fail(const std::string& what, const std::exception& e) const {
    throw Error("distributed training, rank " + std::to_string(options.rank) + " of " +
                std::to_string(options.world_size) + ": " + what +
                " failed; another rank stopped or did not answer within " +
                std::to_string(static_cast<int>(options.timeout_s)) + " s (" + e.what() + ")");
  }
};

ProcessGroup::ProcessGroup(const DistributedOptions& o)
    : impl_(std::make_unique<Impl>()), rank_(o.rank), world_size_(o.world_size) {
  o.validate();
  impl_->options = o;
  const std::string where = o.master_addr + ":" + std::to_string(o.master_port);
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<std::uint16_t>(o.master_port);
    so.isServer = o.rank == 0;
    so.numWorkers = o.world_size;
    so.waitWorkers = true;
    so.timeout = millis(o.timeout_s);
    impl_->store = c10::make_intrusive<c10d::TCPStore>(o.master_addr, so);
  } catch (const std::exception& e) {
    throw Error(
        "distributed training, rank " + std::to_string(o.rank) + " of " +
        std::to_string(o.world_size) + ": cannot " +
        (o.rank == 0 ? "serve the rendezvous store on " : "reach the rendezvous store at ") +
        where + " within " + std::to_string(static_cast<int>(o.timeout_s)) +
        " s; check MASTER_ADDR / --master and that every rank was started (" + e.what() + ")");
  }
  try {
    auto go = c10d::ProcessGroupGloo::Options::create(millis(o.timeout_s));
    // Loopback runs stay on 127.0.0.1; otherwise Gloo picks the interface (GLOO_SOCKET_IFNAME).
    if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"))
      go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
    else if (loopback(o.master_addr))
      go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      go->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    impl_->group =
        c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, o.rank, o.world_size, go);
  } catch (const std::exception& e) {
    impl_->fail("connecting the process group", e);
  }
}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::allreduce_sum(torch::Tensor& flat) {
  try {
    std::vector<at::Tensor> t{flat};
    impl_->group->allreduce(t)->wait();
  } catch (const std::exception& e) {
    impl_->fail("an all-reduce", e);
  }
}

void ProcessGroup::broadcast(torch::Tensor& flat) {
  try {
    std::vector<at::Tensor> t{flat};
    c10d::BroadcastOptions bo;
    bo.rootRank = 0;
    impl_->group->broadcast(t, bo)->wait();
  } catch (const std::exception& e) {
    impl_->fail("a broadcast", e);
  }
}

std::string ProcessGroup::share_text(const std::string& key, const std::string& text) {
  try {
    if (rank_ == 0) {
      impl_->store->set(key, std::vector<std::uint8_t>(text.begin(), text.end()));
      return text;
    }
    const std::vector<std::uint8_t> v = impl_->store->get(key);  // waits up to the timeout
    return std::string(v.begin(), v.end());
  } catch (const std::exception& e) {
    impl_->fail("reading '" + key + "' from rank 0", e);
  }
}

}  // namespace sacrwb::experiment
