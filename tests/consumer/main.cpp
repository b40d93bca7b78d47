// Consumer of an installed evade: runs the generated policy's golden check and one controller
// step; exit 0 only if every golden output is bit-identical.
#include <cmath>
#include <cstdio>

#include "my_policy.hpp"
#include "my_policy_golden.hpp"

int main() {
  const my_policy::golden::CheckResult r = my_policy::golden::check_all();
  std::printf("golden: compared %d, mismatches %d\n", r.compared, r.mismatches);

  my_policy::State state;
  my_policy::reset(&state);
  const evade::RawInputs in = my_policy::golden::step_input(0);
  float qdot[my_policy::kActDim];
  my_policy::controller_step(in, &state, qdot);
  bool finite = true;
  for (int j = 0; j < my_policy::kActDim; ++j) finite = finite && std::isfinite(qdot[j]);
  std::printf("model %s (%s), qdot[0] = %.9g rad/s\n", my_policy::kModelFile,
              my_policy::kContentHash, static_cast<double>(qdot[0]));
  return r.compared > 0 && r.mismatches == 0 && finite ? 0 : 1;
}
