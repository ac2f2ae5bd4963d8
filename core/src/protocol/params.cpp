#include "softjoint/protocol/params.hpp"

#include <cmath>
#include <cstring>

namespace softjoint::protocol {

const ParamInfo* find_param(uint16_t id) {
  for (const ParamInfo& info : kParamTable) {
    if (info.id == id) return &info;
  }
  return nullptr;
}

const ParamInfo* find_param(const char* name) {
  if (name == nullptr) return nullptr;
  for (const ParamInfo& info : kParamTable) {
    if (std::strcmp(info.name, name) == 0) return &info;
  }
  return nullptr;
}

ParamStatus check_param_value(const ParamInfo& info, float value) {
  // Written so that NaN fails the comparison and lands in kOutOfRange.
  if (!(value >= info.min && value <= info.max)) return ParamStatus::kOutOfRange;
  if (info.type != ParamType::kFloat32 && std::floor(value) != value) return ParamStatus::kNotInteger;
  return ParamStatus::kOk;
}

ParamStatus check_param_set(const ParamInfo& info, float value, bool armed) {
  if (info.read_only) return ParamStatus::kReadOnly;
  if (armed) return ParamStatus::kBusyArmed;
  return check_param_value(info, value);
}

}  // namespace softjoint::protocol
