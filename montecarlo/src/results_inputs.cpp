// Results writer: the input-file digests (root input_files / input_digests) and the --resume
// check that the files the campaign reads are the ones the stored runs were computed from.
#include "navmc/config/toml_table.hpp"
#include "results_writer_impl.hpp"

#include <fmt/format.h>

namespace navmc::mc {

void write_input_attrs(const h5::Id& file, const std::vector<InputFile>& inputs) {
  std::vector<std::string> paths, digests;
  for (const InputFile& i : inputs) {
    paths.push_back(i.path);
    digests.push_back(i.sha256);
  }
  schema::put(file, schema::root::kInputFiles, paths);
  schema::put(file, schema::root::kInputDigests, digests);
}

void check_inputs_unchanged(const schema::AttrReader& root, const std::string& path,
                            const std::vector<InputFile>& inputs) {
  const auto stored_paths = root.get<std::vector<std::string>>(schema::root::kInputFiles);
  const auto stored = root.get<std::vector<std::string>>(schema::root::kInputDigests);
  if (stored.size() != stored_paths.size())
    throw ConfigError(fmt::format("{}: cannot --resume: input_files ({}) and input_digests ({}) differ in length",
                                  path, stored_paths.size(), stored.size()));
  // Same campaign and scenario text (checked before) give the same files in the same order; the
  // paths themselves may differ when the resume runs from another working directory.
  if (stored.size() != inputs.size())
    throw ConfigError(fmt::format("{}: cannot --resume: the campaign reads {} input files, the file was written "
                                  "from {} (use --force to start over)",
                                  path, inputs.size(), stored.size()));
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (stored[i] == inputs[i].sha256) continue;
    throw ConfigError(fmt::format("{}: cannot --resume: input file {} changed since the runs in the file were "
                                  "computed (SHA-256 {} in the file, {} now); restore it, or use --force to "
                                  "start over",
                                  path, inputs[i].path, stored[i].substr(0, 16), inputs[i].sha256.substr(0, 16)));
  }
}

}  // namespace navmc::mc
