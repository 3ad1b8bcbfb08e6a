// Reader of the campaign results file. Layout: montecarlo/SCHEMA.md (format navmc-campaign 1.x).
// Only the HDF5 C API is used; identifiers are owned by navmc::mc::h5::Id (montecarlo/h5.hpp).
#include "navmc/analysis/campaign_file.hpp"

#include "navmc/montecarlo/h5.hpp"

#include <hdf5.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

namespace navmc::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// RAII identifiers and error silencing come from the campaign layer's thin HDF5 wrapper.
using Hid = mc::h5::Id;
using Quiet = mc::h5::QuietErrors;

bool link_exists(hid_t loc, const std::string& path) {
  // Check each component: H5Lexists fails (not false) when an intermediate group is missing.
  std::string prefix;
  std::size_t pos = 0;
  while (pos <= path.size()) {
    const std::size_t next = path.find('/', pos);
    if (!prefix.empty()) prefix.push_back('/');
    prefix.append(path, pos, next == std::string::npos ? std::string::npos : next - pos);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) break;
    pos = next + 1;
  }
  return true;
}

bool has_attr(hid_t loc, const std::string& name) { return H5Aexists(loc, name.c_str()) > 0; }

std::string read_string_attr(hid_t loc, const std::string& name) {
  Hid a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  if (!a.valid()) return "";
  Hid t(H5Aget_type(a.get()));
  if (H5Tget_class(t.get()) != H5T_STRING) return "";
  Hid space(H5Aget_space(a.get()));
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return "";
  if (H5Tis_variable_str(t.get()) > 0) {
    Hid mt(H5Tcopy(H5T_C_S1));
    H5Tset_size(mt.get(), H5T_VARIABLE);
    H5Tset_cset(mt.get(), H5Tget_cset(t.get()));
    char* s = nullptr;
    if (H5Aread(a.get(), mt.get(), &s) < 0) return "";
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  const std::size_t n = H5Tget_size(t.get());
  std::string buf(n, '\0');
  Hid mt(H5Tcopy(H5T_C_S1));
  H5Tset_size(mt.get(), n);
  if (H5Aread(a.get(), mt.get(), buf.data()) < 0) return "";
  buf.resize(std::strlen(buf.c_str()));
  return buf;
}

std::vector<std::string> read_strings_attr(hid_t loc, const std::string& name) {
  std::vector<std::string> out;
  Hid a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  if (!a.valid()) return out;
  Hid t(H5Aget_type(a.get()));
  if (H5Tget_class(t.get()) != H5T_STRING) return out;
  Hid space(H5Aget_space(a.get()));
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n <= 0) return out;
  if (H5Tis_variable_str(t.get()) > 0) {
    Hid mt(H5Tcopy(H5T_C_S1));
    H5Tset_size(mt.get(), H5T_VARIABLE);
    H5Tset_cset(mt.get(), H5Tget_cset(t.get()));
    std::vector<char*> p(static_cast<std::size_t>(n), nullptr);
    if (H5Aread(a.get(), mt.get(), p.data()) < 0) return out;
    for (char* s : p) out.emplace_back(s ? s : "");
    H5Dvlen_reclaim(mt.get(), space.get(), H5P_DEFAULT, p.data());
    return out;
  }
  const std::size_t sz = H5Tget_size(t.get());
  std::vector<char> buf(sz * static_cast<std::size_t>(n));
  Hid mt(H5Tcopy(H5T_C_S1));
  H5Tset_size(mt.get(), sz);
  if (H5Aread(a.get(), mt.get(), buf.data()) < 0) return out;
  for (hssize_t i = 0; i < n; ++i) {
    const char* s = buf.data() + static_cast<std::size_t>(i) * sz;
    out.emplace_back(s, strnlen(s, sz));
  }
  return out;
}

std::vector<double> read_doubles_attr(hid_t loc, const std::string& name) {
  std::vector<double> out;
  Hid a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  if (!a.valid()) return out;
  Hid t(H5Aget_type(a.get()));
  const H5T_class_t cls = H5Tget_class(t.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) return out;
  Hid space(H5Aget_space(a.get()));
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n <= 0) return out;
  out.resize(static_cast<std::size_t>(n));
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, out.data()) < 0) out.clear();
  return out;
}

}  // namespace

std::string CellInfo::factor(const std::string& key) const {
  for (std::size_t i = 0; i < factors.size(); ++i)
    if (factors[i] == key && i < factor_values.size()) return factor_values[i];
  return "";
}

bool CellInfo::outage(double& start, double& end) const {
  for (std::size_t i = 0; i < outage_start.size() && i < outage_length.size(); ++i)
    if (outage_length[i] > 0.0) {
      start = outage_start[i];
      end = outage_start[i] + outage_length[i];
      return true;
    }
  return false;
}

struct CampaignFile::Impl {
  Hid file;
};

CampaignFile::CampaignFile(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  const Quiet quiet;
  if (!std::filesystem::exists(path)) throw AnalysisInputError(path + ": no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw AnalysisInputError(path + ": not an HDF5 file (expected a campaign written by `navmc run`)");
  impl_->file = Hid(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!impl_->file.valid()) {
    // A file still open by a writer in SWMR mode can only be read in SWMR-read mode.
    impl_->file = Hid(H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT));
    if (!impl_->file.valid()) throw AnalysisInputError(path + ": cannot open the HDF5 file");
  }
  const hid_t f = impl_->file.get();
  const std::string format = read_string_attr(f, "format");
  if (format != kCampaignFormat)
    throw AnalysisInputError(fmt::format(
        "{}: not a navmc campaign file (root attribute `format` is {}, expected \"{}\")", path,
        has_attr(f, "format") ? "\"" + format + "\"" : "missing", kCampaignFormat));
  const std::vector<double> v = read_doubles_attr(f, "format_version");
  if (v.size() != 2)
    throw AnalysisInputError(path + ": root attribute `format_version` missing or not {major, minor}");
  version_ = {static_cast<std::int64_t>(v[0]), static_cast<std::int64_t>(v[1])};
  if (version_[0] != kCampaignFormatMajor)
    throw AnalysisInputError(fmt::format(
        "{}: campaign format version {}.{} is not supported (this navmc reads {}.x); use the navmc "
        "version that wrote it",
        path, version_[0], version_[1], kCampaignFormatMajor));
  if (!link_exists(f, "cells")) throw AnalysisInputError(path + ": group `/cells` missing");
  Hid cells(H5Gopen2(f, "cells", H5P_DEFAULT));
  H5G_info_t info{};
  H5Gget_info(cells.get(), &info);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[256] = {};
    if (H5Lget_name_by_idx(cells.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf,
                           H5P_DEFAULT) > 0)
      names.emplace_back(buf);
  }
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) {
    CellInfo c;
    c.group = "cells/" + n;
    Hid g(H5Gopen2(f, c.group.c_str(), H5P_DEFAULT));
    if (!g.valid()) continue;
    const hid_t gi = g.get();
    auto num = [&](const char* key, double fallback) {
      const std::vector<double> x = read_doubles_attr(gi, key);
      return x.empty() ? fallback : x[0];
    };
    c.index = static_cast<int>(num("index", 0));
    c.name = read_string_attr(gi, "name");
    if (c.name.empty()) c.name = n;
    c.runs = static_cast<int>(num("runs", 0));
    c.n_states = static_cast<int>(num("n_states", 17));
    c.coupling = read_string_attr(gi, "eff_coupling");
    c.imu_grade = read_string_attr(gi, "eff_imu_grade");
    c.filter_imu_grade = read_string_attr(gi, "eff_filter_imu_grade");
    c.r_scale = num("eff_r_scale", 1.0);
    c.q_scale = num("eff_q_scale", 1.0);
    c.record_interval = num("eff_record_interval_s", 1.0);
    c.outage_start = read_doubles_attr(gi, "eff_outage_start_s");
    c.outage_length = read_doubles_attr(gi, "eff_outage_length_s");
    c.outage_kind = read_strings_attr(gi, "eff_outage_kind");
    c.factors = read_strings_attr(gi, "factors");
    for (const std::string& key : c.factors) {
      const std::string s = read_string_attr(gi, key);
      if (!s.empty()) {
        c.factor_values.push_back(s);
      } else {
        const std::vector<double> x = read_doubles_attr(gi, key);
        c.factor_values.push_back(x.empty() ? "" : fmt::format("{}", x[0]));
      }
    }
    if (has_attr(gi, "matched_model")) c.matched_model = num("matched_model", 0) != 0.0;
    c.matched_model_reason = read_string_attr(gi, "matched_model_reason");
    c.gps_rate_hz = num("eff_gps_rate_hz", 0.0);
    c.has_gps_whiteness = link_exists(gi, "run_whiteness_lag_sum") && link_exists(gi, "run_whiteness_lag_count") &&
                          link_exists(gi, "run_whiteness_sq_sum") && link_exists(gi, "run_whiteness_sq_count");
    if (link_exists(gi, "truth_states") && link_exists(gi, "estimate_states")) {
      Hid d(H5Dopen2(gi, "truth_states", H5P_DEFAULT));
      Hid sp(H5Dget_space(d.get()));
      hsize_t dims[3] = {0, 0, 0};
      if (H5Sget_simple_extent_ndims(sp.get()) == 3) H5Sget_simple_extent_dims(sp.get(), dims, nullptr);
      c.trajectory_runs = static_cast<int>(dims[0]);
    }
    c.has_histories = link_exists(gi, "nees") && link_exists(gi, "error");
    c.has_innovations = link_exists(gi, "innovations");
    c.has_covariance = link_exists(gi, "covariance");
    for (const char* required : {"time", "run_done", "run_status", "stats/count", "stats/nees_mean"})
      if (!link_exists(gi, required))
        throw AnalysisInputError(
            fmt::format("{}: cell `{}` ({}): dataset `{}` missing", path, c.name, c.group, required));
    cells_.push_back(std::move(c));
  }
  if (cells_.empty()) throw AnalysisInputError(path + ": the campaign has no cells");
}

CampaignFile::~CampaignFile() = default;

const CellInfo& CampaignFile::cell(const std::string& name) const {
  for (const CellInfo& c : cells_)
    if (c.name == name || c.group == "cells/" + name || c.group == name) return c;
  for (const CellInfo& c : cells_)
    if (fmt::format("{}", c.index) == name) return c;
  std::string list;
  for (const CellInfo& c : cells_) list += fmt::format("\n  {} ({})", c.name, c.index);
  throw AnalysisInputError(fmt::format("{}: no cell named `{}`; the cells are:{}", path_, name, list));
}

std::string CampaignFile::root_string(const std::string& name) const {
  const Quiet quiet;
  return read_string_attr(impl_->file.get(), name);
}

namespace {

Hid open_dataset(hid_t file, const std::string& path_name, const CellInfo& cell,
                 const std::string& name) {
  const std::string full = cell.group + "/" + name;
  if (!link_exists(file, full))
    throw AnalysisInputError(fmt::format("{}: cell `{}`: dataset `{}` missing", path_name, cell.name, name));
  Hid d(H5Dopen2(file, full.c_str(), H5P_DEFAULT));
  if (!d.valid())
    throw AnalysisInputError(fmt::format("{}: cell `{}`: cannot open dataset `{}`", path_name, cell.name, name));
  return d;
}

std::vector<hsize_t> extent(const Hid& d) {
  Hid s(H5Dget_space(d.get()));
  const int rank = H5Sget_simple_extent_ndims(s.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(s.get(), dims.data(), nullptr);
  return dims;
}

// Read a hyperslab (start/count per axis) into `out` as `mem_type`.
void read_slab(const Hid& d, hid_t mem_type, const std::vector<hsize_t>& start,
               const std::vector<hsize_t>& count, void* out, const std::string& what) {
  hsize_t n = 1;
  for (hsize_t c : count) n *= c;
  if (n == 0) return;
  Hid fs(H5Dget_space(d.get()));
  if (H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0)
    throw AnalysisInputError(what + ": selection outside the dataset");
  Hid ms(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
  if (H5Dread(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, out) < 0)
    throw AnalysisInputError(what + ": read failed");
}

template <typename T>
std::vector<T> read_whole(const Hid& d, hid_t mem_type, const std::string& what) {
  const std::vector<hsize_t> dims = extent(d);
  hsize_t n = 1;
  for (hsize_t x : dims) n *= x;
  std::vector<T> out(n);
  if (n == 0) return out;
  read_slab(d, mem_type, std::vector<hsize_t>(dims.size(), 0), dims, out.data(), what);
  return out;
}

}  // namespace

std::vector<int> CampaignFile::run_status(const CellInfo& cell) const {
  const Quiet quiet;
  const hid_t f = impl_->file.get();
  const std::string w = path_ + ": cell `" + cell.name + "`";
  const std::vector<std::int64_t> done =
      read_whole<std::int64_t>(open_dataset(f, path_, cell, "run_done"), H5T_NATIVE_INT64, w + " run_done");
  const std::vector<std::int64_t> status = read_whole<std::int64_t>(
      open_dataset(f, path_, cell, "run_status"), H5T_NATIVE_INT64, w + " run_status");
  std::vector<int> out(status.size(), -1);
  for (std::size_t i = 0; i < status.size() && i < done.size(); ++i)
    out[i] = done[i] ? static_cast<int>(status[i]) : -1;
  return out;
}

std::vector<int> CampaignFile::ok_runs(const CellInfo& cell) const {
  std::vector<int> out;
  const std::vector<int> s = run_status(cell);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] == 0) out.push_back(static_cast<int>(i));
  return out;
}

std::vector<double> CampaignFile::run_scalar(const CellInfo& cell, const std::string& dataset) const {
  const Quiet quiet;
  return read_whole<double>(open_dataset(impl_->file.get(), path_, cell, dataset), H5T_NATIVE_DOUBLE,
                            path_ + ": cell `" + cell.name + "` " + dataset);
}

CellStats CampaignFile::stats(const CellInfo& cell) const {
  const Quiet quiet;
  const hid_t f = impl_->file.get();
  const std::string w = path_ + ": cell `" + cell.name + "` ";
  auto dbl = [&](const char* name) {
    return read_whole<double>(open_dataset(f, path_, cell, name), H5T_NATIVE_DOUBLE, w + name);
  };
  auto i64 = [&](const char* name) {
    return read_whole<std::int64_t>(open_dataset(f, path_, cell, name), H5T_NATIVE_INT64, w + name);
  };
  CellStats s;
  s.time = dbl("time");
  s.count = i64("stats/count");
  s.error_mean = dbl("stats/error_mean");
  s.error_std = dbl("stats/error_std");
  s.error_rms = dbl("stats/error_rms");
  s.variance_mean = dbl("stats/variance_mean");
  s.nees_mean = dbl("stats/nees_mean");
  s.nees_block_mean = dbl("stats/nees_block_mean");
  s.nis_sum = dbl("stats/nis_sum");
  s.nis_dof_sum = i64("stats/nis_dof_sum");
  s.ned_rms = dbl("stats/ned_error_rms");
  s.ned_mean = dbl("stats/ned_error_mean");
  s.horizontal_rms = dbl("stats/horizontal_error_rms");
  const std::size_t E = s.time.size();
  auto check = [&](const std::vector<double>& v, std::size_t width, const char* name) {
    if (v.size() != E * width)
      throw AnalysisInputError(fmt::format("{}dataset `{}` has {} values, expected {} epochs x {}", w,
                                           name, v.size(), E, width));
  };
  if (s.count.size() != E) throw AnalysisInputError(w + "stats/count does not match `time`");
  check(s.error_mean, 17, "stats/error_mean");
  check(s.variance_mean, 17, "stats/variance_mean");
  check(s.nees_mean, 1, "stats/nees_mean");
  check(s.nees_block_mean, 6, "stats/nees_block_mean");
  check(s.ned_rms, 9, "stats/ned_error_rms");
  return s;
}

RunHistory CampaignFile::read_run(const CellInfo& cell, int run, const RunFields& fl) const {
  const Quiet quiet;
  const hid_t f = impl_->file.get();
  const std::string w = fmt::format("{}: cell `{}` run {}", path_, cell.name, run);
  if (!cell.has_histories)
    throw AnalysisInputError(fmt::format(
        "{}: cell `{}` has no per-run histories (campaign written with store = \"summary\")", path_,
        cell.name));
  RunHistory h;
  const Hid nees = open_dataset(f, path_, cell, "nees");
  const std::vector<hsize_t> dims = extent(nees);
  if (dims.size() != 2 || run < 0 || static_cast<hsize_t>(run) >= dims[0])
    throw AnalysisInputError(w + ": no such run");
  const hsize_t r = static_cast<hsize_t>(run), E = dims[1];
  h.epochs = static_cast<int>(E);
  auto vec = [&](const char* name, hsize_t width, std::vector<double>& out) {
    const Hid d = open_dataset(f, path_, cell, name);
    out.assign(E * width, kNaN);
    if (width == 1)
      read_slab(d, H5T_NATIVE_DOUBLE, {r, 0}, {1, E}, out.data(), w + " " + name);
    else
      read_slab(d, H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, E, width}, out.data(), w + " " + name);
  };
  if (fl.nees) vec("nees", 1, h.nees);
  if (fl.error) vec("error", 17, h.error);
  if (fl.sigma) vec("sigma", 17, h.sigma);
  if (fl.nees_block) vec("nees_block", 6, h.nees_block);
  if (fl.nis) {
    vec("nis", 1, h.nis);
    const Hid d = open_dataset(f, path_, cell, "nis_dof");
    h.nis_dof.assign(E, 0);
    read_slab(d, H5T_NATIVE_INT16, {r, 0}, {1, E}, h.nis_dof.data(), w + " nis_dof");
  }
  if (fl.ned) {
    vec("pos_error_ned", 3, h.pos_ned);
    vec("vel_error_ned", 3, h.vel_ned);
    vec("att_error_rpy_deg", 3, h.att_rpy_deg);
  }
  if (fl.innovations && cell.has_innovations) {
    h.innovation_offset.assign(E, -1);
    h.innovation_count.assign(E, 0);
    read_slab(open_dataset(f, path_, cell, "innovation_offset"), H5T_NATIVE_INT64, {r, 0}, {1, E},
              h.innovation_offset.data(), w + " innovation_offset");
    read_slab(open_dataset(f, path_, cell, "innovation_count"), H5T_NATIVE_INT16, {r, 0}, {1, E},
              h.innovation_count.data(), w + " innovation_count");
    std::int64_t first = std::numeric_limits<std::int64_t>::max(), last = -1;
    for (hsize_t k = 0; k < E; ++k)
      if (h.innovation_offset[k] >= 0 && h.innovation_count[k] > 0) {
        first = std::min(first, h.innovation_offset[k]);
        last = std::max(last, h.innovation_offset[k] + h.innovation_count[k]);
      }
    if (last > first) {
      Hid mt(H5Tcreate(H5T_COMPOUND, sizeof(StoredInnovation)));
      H5Tinsert(mt.get(), "prn", HOFFSET(StoredInnovation, prn), H5T_NATIVE_INT16);
      H5Tinsert(mt.get(), "kind", HOFFSET(StoredInnovation, kind), H5T_NATIVE_UINT8);
      H5Tinsert(mt.get(), "accepted", HOFFSET(StoredInnovation, accepted), H5T_NATIVE_UINT8);
      H5Tinsert(mt.get(), "normalized", HOFFSET(StoredInnovation, normalized), H5T_NATIVE_FLOAT);
      h.innovations.resize(static_cast<std::size_t>(last - first));
      h.innovation_first = first;
      read_slab(open_dataset(f, path_, cell, "innovations"), mt.get(),
                {static_cast<hsize_t>(first)}, {static_cast<hsize_t>(last - first)},
                h.innovations.data(), w + " innovations");
    }
  }
  return h;
}

std::array<WhitenessSums, kWhitenessKinds> CampaignFile::gps_whiteness(const CellInfo& cell,
                                                                      const std::vector<int>& runs) const {
  const Quiet quiet;
  const hid_t f = impl_->file.get();
  const std::string w = path_ + ": cell `" + cell.name + "`";
  const Hid ls = open_dataset(f, path_, cell, "run_whiteness_lag_sum");
  const Hid lc = open_dataset(f, path_, cell, "run_whiteness_lag_count");
  const Hid qs = open_dataset(f, path_, cell, "run_whiteness_sq_sum");
  const Hid qc = open_dataset(f, path_, cell, "run_whiteness_sq_count");
  const std::vector<hsize_t> dims = extent(ls);
  if (dims.size() != 3 || dims[1] != kWhitenessKinds || dims[2] != kWhitenessLags)
    throw AnalysisInputError(fmt::format("{}: dataset `run_whiteness_lag_sum` is not [R, {}, {}]", w,
                                         kWhitenessKinds, kWhitenessLags));
  std::array<WhitenessSums, kWhitenessKinds> out{};
  // Blocks of runs: a few hundred KiB whatever R is.
  constexpr hsize_t kBlock = 4096;
  const hsize_t K = kWhitenessKinds, L = kWhitenessLags;
  std::vector<double> a(kBlock * K * L), c(kBlock * K);
  std::vector<std::int64_t> b(kBlock * K * L), d(kBlock * K);
  std::size_t i = 0;
  while (i < runs.size()) {
    const hsize_t first = static_cast<hsize_t>(runs[i]);
    hsize_t last = first;  // the block covers runs [first, first + kBlock)
    std::size_t j = i;
    while (j < runs.size() && static_cast<hsize_t>(runs[j]) < first + kBlock) last = static_cast<hsize_t>(runs[j++]);
    if (last >= dims[0]) throw AnalysisInputError(fmt::format("{}: run {} outside run_whiteness_*", w, last));
    const hsize_t n = last - first + 1;
    read_slab(ls, H5T_NATIVE_DOUBLE, {first, 0, 0}, {n, K, L}, a.data(), w + " run_whiteness_lag_sum");
    read_slab(lc, H5T_NATIVE_INT64, {first, 0, 0}, {n, K, L}, b.data(), w + " run_whiteness_lag_count");
    read_slab(qs, H5T_NATIVE_DOUBLE, {first, 0}, {n, K}, c.data(), w + " run_whiteness_sq_sum");
    read_slab(qc, H5T_NATIVE_INT64, {first, 0}, {n, K}, d.data(), w + " run_whiteness_sq_count");
    for (; i < j; ++i) {
      const hsize_t r = static_cast<hsize_t>(runs[i]) - first;
      for (hsize_t m = 0; m < K; ++m) {
        WhitenessSums& s = out[m];
        for (hsize_t l = 0; l < L; ++l) {
          s.lag_sum[l] += a[(r * K + m) * L + l];
          s.lag_count[l] += b[(r * K + m) * L + l];
        }
        s.sq_sum += c[r * K + m];
        s.sq_count += d[r * K + m];
      }
    }
  }
  return out;
}

}  // namespace navmc::analysis
