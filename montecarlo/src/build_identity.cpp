// Build identity of the results files (build_identity.hpp).
#include "navmc/montecarlo/build_identity.hpp"

#include "navmc/montecarlo/results_schema.hpp"
#include "navmc/version.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace navmc::mc {
namespace {

// The instruction-set extensions this translation unit is compiled for: navmc's own code is
// compiled with one set of flags (navmc_options), so they stand for the whole build.
std::string compiled_isa() {
  std::string s;
#if defined(__x86_64__)
  s = "x86-64";
#elif defined(__aarch64__)
  s = "aarch64";
#else
  s = "other";
#endif
#if defined(__SSE4_2__)
  s += " sse4.2";
#endif
#if defined(__AVX__)
  s += " avx";
#endif
#if defined(__AVX2__)
  s += " avx2";
#endif
#if defined(__FMA__)
  s += " fma";
#endif
#if defined(__AVX512F__)
  s += " avx512f";
#endif
#if defined(__AVX512DQ__)
  s += " avx512dq";
#endif
#if defined(__AVX512VL__)
  s += " avx512vl";
#endif
#if defined(__ARM_NEON)
  s += " neon";
#endif
#if defined(__ARM_FEATURE_FMA)
  s += " fma";
#endif
  return s;
}

std::string string_or_unknown(const h5::Id& f, const schema::AttrDef& a) {
  if (!h5::has_attr(f, a.name) || h5::attr_info(f, a.name).type_class != h5::TypeClass::kString) return "unknown";
  return h5::read_attr_string(f, a.name);
}

}  // namespace

std::string BuildIdentity::summary() const {
  return fmt::format("navmc {} (git {}), {}, flags \"{}\", isa \"{}\", native {}", navmc_version, git_revision,
                     compiler, flags, isa, native ? "on" : "off");
}

BuildIdentity this_build() {
  BuildIdentity b;
  b.navmc_version = kVersion;
  b.git_revision = kGitRevision;
  b.compiler = kBuildCompiler;
  b.flags = kBuildFlags;
  b.isa = compiled_isa();
  b.native = kBuildNative;
  return b;
}

void write_build_identity(const h5::Id& f, const BuildIdentity& b) {
  namespace r = schema::root;
  schema::put(f, r::kNavmcVersion, b.navmc_version);
  schema::put(f, r::kGitRevision, b.git_revision);
  schema::put(f, r::kBuildCompiler, b.compiler);
  schema::put(f, r::kBuildFlags, b.flags);
  schema::put(f, r::kBuildIsa, b.isa);
  schema::put(f, r::kBuildNative, std::int64_t{b.native ? 1 : 0});
  schema::put(f, r::kMixedBuilds, std::vector<std::string>{});
}

BuildIdentity read_build_identity(const h5::Id& f) {
  namespace r = schema::root;
  BuildIdentity b;
  b.navmc_version = string_or_unknown(f, r::kNavmcVersion);
  b.git_revision = string_or_unknown(f, r::kGitRevision);
  b.compiler = string_or_unknown(f, r::kBuildCompiler);
  b.flags = string_or_unknown(f, r::kBuildFlags);
  b.isa = string_or_unknown(f, r::kBuildIsa);
  b.native = h5::has_attr(f, r::kBuildNative.name) &&
             h5::attr_info(f, r::kBuildNative.name).type_class == h5::TypeClass::kInteger &&
             h5::read_attr_int(f, r::kBuildNative.name) == 1;
  return b;
}

std::vector<std::string> read_mixed_builds(const h5::Id& f) {
  const char* name = schema::root::kMixedBuilds.name;
  if (!h5::has_attr(f, name) || h5::attr_info(f, name).type_class != h5::TypeClass::kString) return {};
  return h5::read_attr_strings(f, name);
}

std::vector<std::string> combine_builds(const std::vector<BuildIdentity>& builds,
                                        const std::vector<std::vector<std::string>>& mixed_lists) {
  std::vector<std::string> all;
  const auto add = [&all](const std::string& s) {
    if (std::find(all.begin(), all.end(), s) == all.end()) all.push_back(s);
  };
  for (const BuildIdentity& b : builds) add(b.summary());
  for (const auto& list : mixed_lists)
    for (const std::string& s : list) add(s);
  if (all.size() <= 1) return {};
  return all;
}

}  // namespace navmc::mc
