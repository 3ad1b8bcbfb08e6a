// Results writer, resume part 2: a file is continued only by the same shard and (unless the user
// allows it explicitly) the same build as the sessions that wrote it.
#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/build_identity.hpp"
#include "results_writer_impl.hpp"

#include <fmt/format.h>

namespace navmc::mc {
namespace {

std::int64_t int_or(const h5::Id& f, const schema::AttrDef& a, std::int64_t fallback) {
  if (!h5::has_attr(f, a.name) || h5::attr_info(f, a.name).type_class != h5::TypeClass::kInteger) return fallback;
  return h5::read_attr_int(f, a.name);
}

std::string describe(const RunSelection& s) {
  return s.all() ? std::string("every run (no --shard)")
                 : fmt::format("shard {} (blocks of {} runs)", s.to_string(), s.block_runs);
}

}  // namespace

RunSelection read_run_selection(const h5::Id& f) {
  namespace r = schema::root;
  RunSelection s;
  s.index = static_cast<std::uint32_t>(int_or(f, r::kShardIndex, 1));
  s.count = static_cast<std::uint32_t>(int_or(f, r::kShardCount, 1));
  s.block_runs = static_cast<std::uint32_t>(int_or(f, r::kShardBlockRuns, RunSelection::kDefaultBlockRuns));
  return s;
}

std::vector<std::string> check_resumable_shard_and_build(const std::string& path, const WriteOptions& o) {
  const h5::Id f = h5::open_file_for_reading(path);
  const RunSelection found = read_run_selection(f);
  const RunSelection& want = o.selection;
  if (found.index != want.index || found.count != want.count || found.block_runs != want.block_runs)
    throw ConfigError(fmt::format("{}: cannot --resume: the file holds {}, this command runs {}", path,
                                  describe(found), describe(want)));
  const BuildIdentity file_build = read_build_identity(f);
  const BuildIdentity me = this_build();
  if (file_build != me && !o.allow_mixed_builds)
    throw ConfigError(fmt::format(
        "{}: cannot --resume: the file was written by another navmc build (file: {}; this program: {}); "
        "results are bitwise reproducible only within one build. Use the same build, --force to start "
        "over, or --allow-mixed-builds to continue (the file then lists both builds in mixed_builds)",
        path, file_build.summary(), me.summary()));
  return combine_builds({file_build, me}, {read_mixed_builds(f)});
}

}  // namespace navmc::mc
