// Whether this CPU runs an Embree kernel set (RenderOptions::embree_isa), so
// tests that compare kernel sets skip the ones it cannot run.
#pragma once

#include <string>

namespace ae::test {

inline bool CpuRunsEmbreeIsa(const std::string& isa) {
  if (isa == "avx") return __builtin_cpu_supports("avx");
  if (isa == "avx2") return __builtin_cpu_supports("x86-64-v3");
  if (isa == "avx512") return __builtin_cpu_supports("x86-64-v4");
  return true;  // "" (the best), sse2, sse4.2: every machine this project targets
}

}  // namespace ae::test
