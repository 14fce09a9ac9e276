// The instruction set this binary was compiled for (the CMake option JETSPH_ARCH, e.g. "native";
// empty by default: the compiler's portable baseline). Vector code sums in another order on
// another instruction set, so log.txt prints it, checkpoints store it, and a resume on another one
// is warned about (as another thread count is).
#pragma once

namespace jetsph {

constexpr const char* instruction_set() {
#if defined(__AVX512F__)
  return "x86-64 AVX-512";
#elif defined(__AVX2__) && defined(__FMA__)
  return "x86-64 AVX2+FMA";
#elif defined(__AVX__)
  return "x86-64 AVX";
#elif defined(__SSE4_2__)
  return "x86-64 SSE4.2";
#elif defined(__x86_64__)
  return "x86-64 SSE2";
#elif defined(__ARM_FEATURE_SVE)
  return "aarch64 SVE";
#elif defined(__ARM_NEON)
  return "aarch64 NEON";
#else
  return "generic";
#endif
}

}  // namespace jetsph
