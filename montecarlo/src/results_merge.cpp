// `navmc merge` (merge.hpp): check that the inputs are one campaign of one build and cover every
// run exactly once, then re-commit every run through the results writer in run order.
#include "navmc/montecarlo/merge.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/build_identity.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/results_file.hpp"
#include "navmc/montecarlo/session_lock.hpp"
#include "results_run_reader.hpp"
#include "results_writer_impl.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

namespace navmc::mc {
namespace {

namespace root = schema::root;
namespace fs = std::filesystem;

// The campaign-describing root attributes of a file: name -> content hash.
std::map<std::string, std::uint64_t> campaign_attrs(const h5::Id& f) {
  std::map<std::string, std::uint64_t> m;
  for (const std::string& a : h5::attr_names(f))
    if (!schema::is_per_file_root_attr(a)) m.emplace(a, digest_attribute(f, a));
  return m;
}

void check_format(const std::string& path, const h5::Id& f) {
  if (!h5::has_attr(f, root::kFormat.name) || h5::attr_info(f, root::kFormat.name).type_class != h5::TypeClass::kString ||
      h5::read_attr_string(f, root::kFormat.name) != schema::kFormatName)
    throw ConfigError(path + ": not a navmc campaign results file");
  const std::vector<std::int64_t> v = h5::has_attr(f, root::kFormatVersion.name)
                                          ? h5::read_attr_ints(f, root::kFormatVersion.name)
                                          : std::vector<std::int64_t>{};
  if (v.size() != 2 || v[0] != schema::kFormatMajor || v[1] != schema::kFormatMinor)
    throw ConfigError(fmt::format("{}: written in another results format; this navmc merges format {}.{}", path,
                                  schema::kFormatMajor, schema::kFormatMinor));
}

// Every input against the first: same campaign attributes (names and contents).
void check_same_campaign(const std::vector<std::unique_ptr<RunReader>>& in) {
  const auto ref = campaign_attrs(in[0]->file());
  for (std::size_t i = 1; i < in.size(); ++i) {
    const auto other = campaign_attrs(in[i]->file());
    std::vector<std::string> differ;
    for (const auto& [name, h] : ref) {
      const auto it = other.find(name);
      if (it == other.end() || it->second != h) differ.push_back(name);
    }
    for (const auto& [name, h] : other)
      if (!ref.count(name)) differ.push_back(name);
    if (!differ.empty()) {
      std::string list;
      for (const std::string& d : differ) list += (list.empty() ? "" : ", ") + d;
      throw ConfigError(fmt::format("{} and {} are not shards of one campaign: root attribute(s) {} differ",
                                    in[i]->path(), in[0]->path(), list));
    }
  }
}

// One build for every input and this program (which recomputes the statistics); otherwise
// refused unless allowed, and the list of builds is returned for `mixed_builds`.
std::vector<std::string> check_builds(const std::vector<std::unique_ptr<RunReader>>& in, bool allow_mixed) {
  std::vector<BuildIdentity> builds;
  std::vector<std::vector<std::string>> mixed;
  for (const auto& r : in) {
    builds.push_back(read_build_identity(r->file()));
    mixed.push_back(read_mixed_builds(r->file()));
  }
  builds.push_back(this_build());
  std::vector<std::string> all = combine_builds(builds, mixed);
  if (all.empty() || allow_mixed) return all;
  std::string list;
  for (std::size_t i = 0; i < in.size(); ++i) list += fmt::format("\n  {}: {}", in[i]->path(), builds[i].summary());
  list += fmt::format("\n  this navmc: {}", builds.back().summary());
  throw ConfigError("the inputs come from different navmc builds (results are bitwise reproducible only within "
                    "one build; merge with the navmc that ran the shards, or pass --allow-mixed-builds to "
                    "record a mixed file):" + list);
}

// "4-7, 12" from sorted run numbers.
std::string ranges(const std::vector<std::uint32_t>& runs) {
  std::string s;
  for (std::size_t i = 0; i < runs.size();) {
    std::size_t j = i;
    while (j + 1 < runs.size() && runs[j + 1] == runs[j] + 1) ++j;
    s += (s.empty() ? "" : ", ") + (i == j ? fmt::format("{}", runs[i]) : fmt::format("{}-{}", runs[i], runs[j]));
    i = j + 1;
  }
  return s;
}

// Which input holds each run of the open cell; throws naming the missing and duplicated runs.
constexpr std::uint32_t kNoOwner = UINT32_MAX;

std::vector<std::uint32_t> owners_of_cell(const std::vector<std::unique_ptr<RunReader>>& in, int cell,
                                          std::uint32_t runs, std::string& missing, std::string& duplicated) {
  std::vector<std::uint32_t> owner(runs, kNoOwner);
  std::vector<std::uint32_t> lost;
  std::map<std::uint32_t, std::string> twice;
  for (std::uint32_t r = 0; r < runs; ++r)
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (!in[i]->done(r)) continue;
      if (owner[r] == kNoOwner) {
        owner[r] = static_cast<std::uint32_t>(i);
      } else {
        auto& who = twice[r];
        if (who.empty()) who = in[owner[r]]->path();
        who += ", " + in[i]->path();
      }
    }
  for (std::uint32_t r = 0; r < runs; ++r)
    if (owner[r] == kNoOwner) lost.push_back(r);
  if (!lost.empty())
    missing += fmt::format("\n  cell {}: runs {} ({} runs)", cell, ranges(lost), lost.size());
  for (const auto& [r, who] : twice) duplicated += fmt::format("\n  cell {} run {}: {}", cell, r, who);
  return owner;
}

// The shards the inputs say they are, for the coverage message ("shards 1/3, 3/3").
std::string shards_found(const std::vector<std::unique_ptr<RunReader>>& in) {
  std::string s;
  for (const auto& r : in) {
    const RunSelection sel = read_run_selection(r->file());
    s += fmt::format("{}{} ({})", s.empty() ? "" : ", ", sel.all() ? std::string("every run") : sel.to_string(),
                     r->path());
  }
  return s;
}

Campaign stored_campaign(const RunReader& r) {
  const h5::Id& f = r.file();
  const std::string text = h5::read_attr_string(f, root::kCampaignText.name);
  const std::string scenario = h5::read_attr_string(f, root::kScenarioText.name);
  const std::string file = h5::read_attr_string(f, root::kCampaignFile.name);
  fs::path base = fs::path(file).parent_path();
  if (base.empty()) base = ".";
  Campaign c = parse_campaign_string(text, file, base.string(),
                                     scenario.empty() ? std::nullopt : std::optional<std::string>(scenario));
  c.runs = static_cast<std::uint32_t>(h5::read_attr_int(f, root::kRunsPerCell.name));
  if (static_cast<std::int64_t>(c.cells.size()) != h5::read_attr_int(f, root::kNCells.name))
    throw ConfigError(r.path() + ": the stored campaign text expands to another number of cells than the file holds");
  return c;
}

// Root attributes the writer does not derive from the campaign text (e.g. digests of input
// files, written by the session that read them) and the build of the runs: taken from the
// first input, whose values every input shares (checked above).
void copy_campaign_root_attrs(const RunReader& first, const std::string& out, const std::vector<std::string>& mixed) {
  const h5::Id f = open_for_writing(out, false, ResultsWriter::kDefaultLockWait);
  for (const std::string& a : h5::attr_names(first.file())) {
    bool build = false;
    for (const schema::AttrDef& d : schema::build_identity_attrs()) build = build || a == d.name;
    if (schema::is_per_file_root_attr(a) && !build) continue;
    if (!h5::has_attr(f, a) || digest_attribute(f, a) != digest_attribute(first.file(), a))
      h5::copy_attr(first.file(), f, a);
  }
  schema::put(f, root::kMixedBuilds, mixed);
}

}  // namespace

MergeOutcome merge_campaign_files(const MergeOptions& o) {
  if (o.inputs.empty()) throw ConfigError("merge: no input files given");
  if (o.output_path.empty()) throw ConfigError("merge: -o: no output file given");
  std::vector<std::unique_ptr<RunReader>> in;
  for (const std::string& p : o.inputs) {
    if (!h5::is_hdf5(p)) throw ConfigError(p + ": not an HDF5 file (or missing)");
    std::error_code ec;
    if (fs::exists(o.output_path, ec) && fs::equivalent(p, o.output_path, ec))
      throw ConfigError(p + ": an input is also the output");
    in.push_back(std::make_unique<RunReader>(p));
    check_format(p, in.back()->file());
  }
  check_same_campaign(in);
  MergeOutcome out;
  out.mixed_builds = check_builds(in, o.allow_mixed_builds);
  const Campaign campaign = stored_campaign(*in[0]);
  out.cells = campaign.cells.size();

  // Coverage first, so a refused merge writes nothing.
  std::string missing, duplicated;
  for (const Cell& cell : campaign.cells) {
    for (auto& r : in) r->open_cell(cell.index, campaign.runs);
    owners_of_cell(in, cell.index, campaign.runs, missing, duplicated);
  }
  if (!missing.empty() || !duplicated.empty())
    throw ConfigError(fmt::format("merge: the inputs do not hold every run exactly once (inputs: {}){}{}{}{}",
                                  shards_found(in), missing.empty() ? "" : "\nruns in no input:", missing,
                                  duplicated.empty() ? "" : "\nruns in more than one input:", duplicated));

  RunOptions check;
  check.output_path = o.output_path;
  check.force = o.force;
  check_output_path(check);
  const SessionLock lock(o.output_path);
  auto writer = ResultsWriter::create(o.output_path, campaign, this_session(1));
  auto last_progress = std::chrono::steady_clock::now();
  const std::uint64_t total = static_cast<std::uint64_t>(campaign.runs) * campaign.cells.size();
  try {
    for (const Cell& cell : campaign.cells) {
      for (auto& r : in) r->open_cell(cell.index, campaign.runs);
      std::string m, d;
      const std::vector<std::uint32_t> owner = owners_of_cell(in, cell.index, campaign.runs, m, d);
      EnsembleAccumulator acc;
      for (std::uint32_t r = 0; r < campaign.runs; ++r) {
        const RunResult run = in[owner[r]]->read(r, campaign.seed);
        writer->check_space(cell.index, run);
        if (schema::enters_statistics(static_cast<int>(run.status), run.large_error,
                                      campaign.output.exclude_large_error_runs))
          acc.add(run);
        // The shard's stored chunks as they are (no decode + recompress); encoded anew only where
        // a layout differs.
        const auto stored = writer->copy_stored_chunks(cell.index, run, in[owner[r]]->cell_group());
        writer->write_run(cell.index, run, acc, stored.get());
        ++out.runs;
        if (o.progress && std::chrono::steady_clock::now() - last_progress > std::chrono::milliseconds(250)) {
          last_progress = std::chrono::steady_clock::now();
          std::fprintf(o.progress, "\rmerge: %llu/%llu runs   ", static_cast<unsigned long long>(out.runs),
                       static_cast<unsigned long long>(total));
          std::fflush(o.progress);
        }
      }
      writer->write_cell_stats(cell.index, acc);
    }
  } catch (...) {
    try {
      writer->close("failed", utc_now_iso8601(), out.runs);
    } catch (...) {
    }
    throw;
  }
  if (o.progress) std::fprintf(o.progress, "\rmerge: %llu/%llu runs\n", static_cast<unsigned long long>(out.runs),
                               static_cast<unsigned long long>(total));
  writer->close("complete", utc_now_iso8601(), out.runs);
  writer.reset();
  copy_campaign_root_attrs(*in[0], o.output_path, out.mixed_builds);
  return out;
}

}  // namespace navmc::mc
