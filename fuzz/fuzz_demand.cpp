// A demand CSV (`--demand flows.csv`, docs/adding-a-scenario.md). Bad input must be an
// InputError; an accepted profile must give finite, ordered arrivals within a bounded effort.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/sim/demand.h"

using sacrwb::sim::DemandGenerator;
using sacrwb::sim::DemandProfile;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  DemandProfile profile;
  try {
    profile = DemandProfile::from_csv_table(sacrwb::parse_csv(text, "fuzz.csv"));
  } catch (const sacrwb::InputError&) {
    return 0;
  }
  DemandGenerator demand(&profile, 7);
  std::vector<DemandGenerator::Arrival> arrivals;
  double t = 0;
  for (int step = 0; step < 120; ++step) {
    t += 1.0;
    const std::size_t before = arrivals.size();
    demand.generate(t, arrivals);
    for (std::size_t i = before; i < arrivals.size(); ++i) {
      const double a = arrivals[i].time_s;
      if (!std::isfinite(a) || a > t || (i > 0 && a < arrivals[i - 1].time_s)) std::abort();
    }
  }
  // At most 3600 veh/h on each of 12 movements: a two-minute draw is far below 10,000.
  if (arrivals.size() > 10000 || !std::isfinite(profile.mean_total_vph(3600.0))) std::abort();
  return 0;
}
