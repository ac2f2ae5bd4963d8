#pragma once
// Looking up and checking parameters against the generated table (param_table.hpp). The joint answers a
// param_request with the ParamStatus these return; the table's limits are the firmware's, so the bus can only
// move a value inside them, never widen them.

#include <cstdint>

#include "softjoint/protocol/messages.hpp"
#include "softjoint/protocol/param_table.hpp"

namespace softjoint::protocol {

// nullptr when no parameter has this id.
const ParamInfo* find_param(uint16_t id);
// nullptr when no parameter has this name.
const ParamInfo* find_param(const char* name);

// Whether `value` may be stored in the parameter: kOk, kNotInteger (integer or bool types given a fractional value),
// kOutOfRange (outside [min, max], NaN or infinite). Does not look at read_only or the joint's state.
ParamStatus check_param_value(const ParamInfo& info, float value);

// check_param_value plus read_only and the armed rule: parameters change only when disarmed.
ParamStatus check_param_set(const ParamInfo& info, float value, bool armed);

}  // namespace softjoint::protocol
