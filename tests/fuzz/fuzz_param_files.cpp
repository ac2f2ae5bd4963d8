// libFuzzer target: the parameter-file loaders. The input's first byte picks the loader, the rest is the text:
//   0: the controller file (load_controller_config_text). What loads must be written back by
//      format_controller_config() as a text that loads again to the same text (nothing lost, nothing invented).
//   1: plant parameters (parse_kv_text + set_plant_param + validate_plant_params): no crash, no UB; accepted
//      values are finite where validation says so.
//   2: one fault line (parse_fault): an accepted fault passes validate_fault.
//   3: one controller override "key=value" on top of the defaults, then the round trip of 0.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "controller_config_file.hpp"
#include "faults.hpp"
#include "fuzz_check.hpp"
#include "kv_file.hpp"
#include "plant_params.hpp"

namespace cl = softjoint::closed_loop;
namespace sim = softjoint::sim;

namespace {

void check_round_trip(const softjoint::joint::ControllerConfig& config) {
  const std::string text = cl::format_controller_config(config);
  softjoint::joint::ControllerConfig again;
  std::string error;
  SJ_FUZZ_CHECK(cl::load_controller_config_text(text, "formatted", {}, &again, &error));
  SJ_FUZZ_CHECK(cl::format_controller_config(again) == text);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string error;
  switch (data[0] % 4) {
    case 0: {
      softjoint::joint::ControllerConfig c;
      if (cl::load_controller_config_text(text, "fuzz", {}, &c, &error)) check_round_trip(c);
      break;
    }
    case 1: {
      sim::KvMap map;
      if (!sim::parse_kv_text(text, &map, &error)) break;
      sim::PlantParams p{};
      bool ok = true;
      for (const auto& [key, entry] : map) ok = ok && sim::set_plant_param(&p, key, entry.value, &error);
      if (ok) sim::validate_plant_params(p, &error);
      break;
    }
    case 2: {
      sim::FaultEvent f;
      if (sim::parse_fault(text, &f, &error)) SJ_FUZZ_CHECK(sim::validate_fault(f, &error));
      break;
    }
    case 3: {
      softjoint::joint::ControllerConfig c;
      std::string key, value;
      if (sim::parse_kv_override(text, &key, &value, &error) && cl::set_controller_config_value(&c, key, value, &error)) {
        check_round_trip(c);
      }
      break;
    }
  }
  return 0;
}
