// Golden check of one generated policy, for the cross-compiler matrix (scripts/bitexact_matrix.sh):
// runs every golden case through the generated code and compares the output bits. Built with
// -DEVADE_POLICY_NS=<name> and the generated directory on the include path; EVADE_POLICY_GOLDEN
// names "<name>_golden.hpp". Prints "compared N mismatches M" and exits 0 only for N > 0, M = 0.
#include <cstdio>

#include EVADE_POLICY_GOLDEN

int main() {
  const EVADE_POLICY_NS::golden::CheckResult r = EVADE_POLICY_NS::golden::check_all();
  std::printf("compared %d mismatches %d\n", r.compared, r.mismatches);
  return r.compared > 0 && r.mismatches == 0 ? 0 : 1;
}
