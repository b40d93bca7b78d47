// Must not link: proves that the no-heap link options of the images catch an allocation
// (tests/firmware_m7.cmake builds it and expects "undefined reference to `__wrap_malloc'").
#include <cstdlib>

void* volatile g_keep;  // the allocation escapes, so the compiler cannot remove it

int main() {
  g_keep = std::malloc(16);
  std::free(g_keep);
  return 0;
}
