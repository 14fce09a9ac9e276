// Which SLURM array task holds a case, as the database stores it (cases.slurm_job):
// "ARRAY_INDEX" once sbatch has answered, "submitting:TOKEN:INDEX" until then (the token is the
// array's --comment, by which a submission whose reply was lost is found again).
#pragma once
#include <string>

namespace jetsweep {

struct TaskRef {
  std::string array;  // empty while the submission is not confirmed
  std::string token;  // only while submitting
  int index = 0;

  static TaskRef submitting(const std::string& token, int index) { return {"", token, index}; }
  static TaskRef parse(const std::string& stored);  // either form
  bool pending() const { return array.empty(); }
  TaskRef in_array(const std::string& array_id) const { return {array_id, "", index}; }
  std::string text() const;  // the stored form; "ARRAY_INDEX" is also SLURM's own name of the task
};

}  // namespace jetsweep
