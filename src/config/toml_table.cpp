#include "navmc/config/toml_table.hpp"

#include <toml.hpp>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

namespace navmc {

struct TomlTable::Impl {
  toml::value value;                      // this table
  std::string file;                       // file name for messages
  std::string path;                       // dotted path of this table ("" at the root)
  mutable std::set<std::string> read;     // keys read so far
};

namespace {

std::string full_key(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string line_of(const toml::value& v) {
  const auto loc = v.location();
  return loc.line() > 0 ? std::to_string(loc.line()) : "?";
}

}  // namespace

TomlTable::TomlTable(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

TomlTable TomlTable::parse_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open file", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_string(ss.str(), path);
}

TomlTable TomlTable::parse_string(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  auto impl = std::make_shared<Impl>();
  try {
    impl->value = toml::parse(in, name);
  } catch (const std::exception& e) {
    throw ConfigError(fmt::format("{}: TOML syntax error: {}", name, e.what()));
  }
  impl->file = name;
  return TomlTable(std::move(impl));
}

const std::string& TomlTable::source_name() const { return impl_->file; }

bool TomlTable::has(const std::string& key) const {
  return impl_->value.as_table().count(key) != 0;
}

std::vector<std::string> TomlTable::keys() const {
  std::vector<std::pair<unsigned long, std::string>> lines;
  for (const auto& [k, v] : impl_->value.as_table()) lines.emplace_back(v.location().line(), k);
  std::sort(lines.begin(), lines.end());
  std::vector<std::string> out;
  for (auto& [l, k] : lines) out.push_back(k);
  return out;
}

std::string TomlTable::where(const std::string& key) const {
  const auto& tab = impl_->value.as_table();
  const auto it = tab.find(key);
  const std::string line = it != tab.end() ? line_of(it->second) : line_of(impl_->value);
  return fmt::format("{}:{}: key '{}'", impl_->file, line, full_key(impl_->path, key));
}

void TomlTable::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(fmt::format("{}: {}", where(key), message));
}

namespace {

const toml::value* lookup(const TomlTable::Impl& impl, const std::string& key) {
  const auto& tab = impl.value.as_table();
  const auto it = tab.find(key);
  if (it == tab.end()) return nullptr;
  impl.read.insert(key);
  return &it->second;
}

}  // namespace

std::optional<double> TomlTable::find_double(const std::string& key) const {
  const toml::value* v = lookup(*impl_, key);
  if (!v) return std::nullopt;
  if (v->is_floating()) return v->as_floating();
  if (v->is_integer()) return static_cast<double>(v->as_integer());
  fail(key, "expected a number");
}

double TomlTable::get_double(const std::string& key) const {
  const auto v = find_double(key);
  if (!v) fail(key, "required key is missing");
  return *v;
}

double TomlTable::get_double(const std::string& key, double fallback) const {
  return find_double(key).value_or(fallback);
}

long long TomlTable::get_int(const std::string& key) const {
  const toml::value* v = lookup(*impl_, key);
  if (!v) fail(key, "required key is missing");
  if (!v->is_integer()) fail(key, "expected an integer");
  return v->as_integer();
}

long long TomlTable::get_int(const std::string& key, long long fallback) const {
  return has(key) ? get_int(key) : fallback;
}

bool TomlTable::get_bool(const std::string& key, bool fallback) const {
  const toml::value* v = lookup(*impl_, key);
  if (!v) return fallback;
  if (!v->is_boolean()) fail(key, "expected true or false");
  return v->as_boolean();
}

std::string TomlTable::get_string(const std::string& key) const {
  const toml::value* v = lookup(*impl_, key);
  if (!v) fail(key, "required key is missing");
  if (!v->is_string()) fail(key, "expected a string");
  return v->as_string().str;
}

std::string TomlTable::get_string(const std::string& key, const std::string& fallback) const {
  return has(key) ? get_string(key) : fallback;
}

std::vector<double> TomlTable::get_double_array(const std::string& key) const {
  const toml::value* v = lookup(*impl_, key);
  if (!v) fail(key, "required key is missing");
  if (!v->is_array()) fail(key, "expected an array of numbers");
  std::vector<double> out;
  for (const auto& e : v->as_array()) {
    if (e.is_floating()) out.push_back(e.as_floating());
    else if (e.is_integer()) out.push_back(static_cast<double>(e.as_integer()));
    else fail(key, "expected an array of numbers");
  }
  return out;
}

std::vector<double> TomlTable::get_double_array(const std::string& key,
                                                std::vector<double> fallback) const {
  return has(key) ? get_double_array(key) : fallback;
}

std::vector<std::string> TomlTable::get_string_array(const std::string& key) const {
  const toml::value* v = lookup(*impl_, key);
  if (!v) fail(key, "required key is missing");
  if (!v->is_array()) fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& e : v->as_array()) {
    if (!e.is_string()) fail(key, "expected an array of strings");
    out.push_back(e.as_string().str);
  }
  return out;
}

std::optional<TomlTable> TomlTable::find_table(const std::string& key) const {
  const toml::value* v = lookup(*impl_, key);
  if (!v) return std::nullopt;
  if (!v->is_table()) fail(key, "expected a table");
  auto impl = std::make_shared<Impl>();
  impl->value = *v;
  impl->file = impl_->file;
  impl->path = full_key(impl_->path, key);
  return TomlTable(std::move(impl));
}

TomlTable TomlTable::table(const std::string& key) const {
  auto t = find_table(key);
  if (!t) fail(key, "required table is missing");
  return *t;
}

std::vector<TomlTable> TomlTable::array_of_tables(const std::string& key) const {
  const toml::value* v = lookup(*impl_, key);
  std::vector<TomlTable> out;
  if (!v) return out;
  if (!v->is_array()) fail(key, "expected an array of tables ([[" + key + "]])");
  std::size_t i = 0;
  for (const auto& e : v->as_array()) {
    if (!e.is_table()) fail(key, "expected an array of tables ([[" + key + "]])");
    auto impl = std::make_shared<Impl>();
    impl->value = e;
    impl->file = impl_->file;
    impl->path = fmt::format("{}[{}]", full_key(impl_->path, key), i++);
    out.push_back(TomlTable(std::move(impl)));
  }
  return out;
}

void TomlTable::finish() const {
  for (const auto& k : keys()) {
    if (!impl_->read.count(k)) fail(k, "unknown key");
  }
}

}  // namespace navmc
