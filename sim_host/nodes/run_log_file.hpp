#pragma once
// A RunLog as a binary file: the rows and refusals exactly as they are in memory (they are plain structs of
// doubles and integers), behind a header that names the format and the struct sizes. The plant node writes it
// (--raw-log) when the run's outputs are to be made elsewhere: under an emulated VM, merging the controller's
// trace and printing the CSV and the exact log take seconds that natively take a fraction of one
// (softjoint_bus_finish). Same machine only: the layout is the compiler's.

#include <string>

#include "lockstep.hpp"

namespace softjoint::nodes {

// False with a reason if the file cannot be written.
bool write_run_log(const closed_loop::RunLog& log, const std::string& path, std::string* error);
// False with a reason if the file cannot be read, is not a run log, was written with other struct sizes or is
// truncated.
bool read_run_log(const std::string& path, closed_loop::RunLog* log, std::string* error);

}  // namespace softjoint::nodes
