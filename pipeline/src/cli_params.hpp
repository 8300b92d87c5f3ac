#pragma once
// Command-line options generated from the settings declarations (gapf/common/param_visitor.hpp):
// the option's name, default, range check and help all come from the one declaration of the
// field. An option is named after its key: the last dotted part, without a unit suffix (_m, _s,
// _deg, _px), '_' -> '-' ("safety_radius" -> --safety-radius, "gps_sigma_m" -> --gps-sigma,
// "time_limit_s" -> --time-limit); a flag that is on by default gets the form --no-<name>. An
// out-of-range value is a CLI11 ValidationError naming the option (exit 2), before any work.
//
// The values are applied after parsing, onto the configuration the command builds (apply), so
// that an option given on the command line wins over a --config file and an option not given
// leaves the file's value.
#include "gapf/common/input_error.hpp"
#include "gapf/common/param_visitor.hpp"
#include "cli_checks.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace gapf::pipeline {

// "--safety-radius" for "safety_radius", "--gps-sigma" for "fusion.gps_sigma_m".
inline std::string optionNameOf(const std::string& key) {
  std::string name = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  for (const char* unit : {"_deg", "_px", "_m", "_s"}) {
    const std::string u = unit;
    if (name.size() > u.size() && name.compare(name.size() - u.size(), u.size(), u) == 0) {
      name.resize(name.size() - u.size());
      break;
    }
  }
  for (char& ch : name)
    if (ch == '_') ch = '-';
  return "--" + name;
}

// A number in `r` (NaN and inf are refused: CLI11's own Range lets NaN through). Messages as
// finiteIn's (cli_checks.hpp): "must be a finite number in [0, 1000], got '-1'".
inline CLI::Validator rangeValidator(const Range& r, bool integer) {
  const std::string req = r.requirement();
  const std::string bound = req.empty() ? std::string() : " " + req.substr(8);  // " in [0, 1000]", " > 0"
  const std::string what = std::string(r.infinite_ok ? "" : "finite ") + (integer ? "integer" : "number") + bound;
  return CLI::Validator(
      [r, integer, what](std::string& text) -> std::string {
        double v = 0.0;
        const std::string not_one = "'" + text + "' is not a number (expected a " + what + ")";
        if (integer) {
          long long n = 0;
          const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
          if (ec != std::errc() || ptr != text.data() + text.size()) return not_one;
          v = static_cast<double>(n);
        } else {
          try {
            std::size_t used = 0;
            v = std::stod(text, &used);
            if (used != text.size()) return not_one;
          } catch (const std::exception&) {
            return not_one;
          }
        }
        if (!r.admits(v)) return "must be a " + what + ", got '" + text + "'";
        return {};
      },
      req.empty() ? std::string() : req.substr(8));  // the help's "NUMBER:in [0, 1000]"
}

// The options of one settings struct C, for the keys asked for.
class DeclaredOptions {
 public:
  // Adds an option to `sub` for each declared field of `defaults` whose dotted key is in `keys`
  // (every key must name a declared number, integer, count, choice, optional number or flag). With `default_from` ("the scenario's") the options override values
  // an input file gives: the help says "(default: <default_from>)" instead of a default value.
  template <class C>
  void add(CLI::App& sub, C defaults, const std::vector<std::string>& keys, const char* default_from = nullptr) {
    Adder a(*this, sub, std::set<std::string>(keys.begin(), keys.end()), default_from);
    visitParams(a, defaults);
    for (const std::string& k : keys)
      if (!entries_.count(k)) throw std::logic_error("no declared setting '" + k + "' to make an option of");
  }

  // Writes the options given on the command line into `target`.
  template <class C>
  void apply(C& target) const {
    Applier a(*this);
    visitParams(a, target);
  }

  // True when the option of `key` was given.
  bool given(const std::string& key) const {
    const auto it = entries_.find(key);
    return it != entries_.end() && it->second->option->count() > 0;
  }

 private:
  struct Entry {
    std::string text;
    bool on = false;  // a flag's
    CLI::Option* option = nullptr;
  };

  class Walker : public ParamVisitor {
   public:
    void object(const char* key, const char*, const std::function<void(ParamVisitor&)>& body) override {
      const std::string saved = prefix_;
      prefix_ += std::string(key) + ".";
      body(*this);
      prefix_ = saved;
    }
    void flag(const char*, bool&, const char*) override {}
    void text(const char*, std::string&, const char*) override {}
    void interval(const char*, double&, double&, const Range&, const char*) override {}
    void perClass(const char*, std::array<double, 4>&, const Range&, const char*) override {}

   protected:
    std::string full(const char* key) const { return prefix_ + key; }
    std::string prefix_;
  };

  class Adder final : public Walker {
   public:
    Adder(DeclaredOptions& o, CLI::App& sub, std::set<std::string> keys, const char* default_from)
        : o_(o), sub_(sub), keys_(std::move(keys)), default_from_(default_from) {}
    void number(const char* key, double& value, const Range& range, const char* doc) override {
      if (Entry* e = add(key, doc)) defaultIs(e->option->type_name("NUMBER"), formatParamNumber(value))->check(rangeValidator(range, false));
    }
    void integer(const char* key, int& value, const Range& range, const char* doc) override {
      if (Entry* e = add(key, doc)) defaultIs(e->option->type_name("INT"), std::to_string(value))->check(rangeValidator(range, true));
    }
    void count(const char* key, std::uint64_t& value, const Range&, const char* doc) override {
      if (Entry* e = add(key, doc)) {
        CLI::Validator digits = seedValidator();
        defaultIs(e->option->type_name("UINT"), std::to_string(value))->check(digits.description(""));
      }
    }
    void choice(const char* key, std::string& value, const std::vector<std::string>& options, const char* doc) override {
      if (Entry* e = add(key, doc)) defaultIs(e->option->type_name("NAME"), value)->check(CLI::IsMember(options));
    }
    void optionalNumber(const char* key, std::optional<double>& value, const Range& range, const char* doc) override {
      if (Entry* e = add(key, doc)) {
        if (value) defaultIs(e->option, formatParamNumber(*value));
        e->option->type_name("NUMBER")->check(rangeValidator(range, false));
      }
    }
    // A flag whose default is off is --<name>; one whose default is on is --no-<name>, which turns it off.
    void flag(const char* key, bool& value, const char* doc) override {
      const std::string k = full(key);
      if (!keys_.count(k)) return;
      auto e = std::make_shared<Entry>();
      e->on = value;
      const std::string name = optionNameOf(k);
      e->option = value ? sub_.add_flag("!--no-" + name.substr(2), e->on, std::string("Turn off (on by default): ") + doc)
                        : sub_.add_flag(name, e->on, helpOf(doc));
      o_.entries_[k] = e;
    }

   private:
    static std::string helpOf(const char* doc) {
      std::string help = doc;  // option help starts with a capital, as the hand-written ones do
      if (!help.empty() && help[0] >= 'a' && help[0] <= 'z') help[0] = static_cast<char>(help[0] - 'a' + 'A');
      return help;
    }
    Entry* add(const char* key, const char* doc) {
      const std::string k = full(key);
      if (!keys_.count(k)) return nullptr;
      auto e = std::make_shared<Entry>();
      std::string help = helpOf(doc);
      if (default_from_) help += std::string(" (default: ") + default_from_ + ")";
      e->option = sub_.add_option(optionNameOf(k), e->text, help);
      o_.entries_[k] = e;
      return e.get();
    }
    CLI::Option* defaultIs(CLI::Option* option, const std::string& value) const {
      return default_from_ ? option : option->default_str(value);
    }
    DeclaredOptions& o_;
    CLI::App& sub_;
    std::set<std::string> keys_;
    const char* default_from_;
  };

  class Applier final : public Walker {
   public:
    explicit Applier(const DeclaredOptions& o) : o_(o) {}
    void number(const char* key, double& value, const Range&, const char*) override {
      if (const Entry* e = given(key)) value = std::stod(e->text);
    }
    void integer(const char* key, int& value, const Range&, const char*) override {
      if (const Entry* e = given(key)) value = std::stoi(e->text);
    }
    void count(const char* key, std::uint64_t& value, const Range&, const char*) override {
      if (const Entry* e = given(key)) value = std::stoull(e->text);
    }
    void choice(const char* key, std::string& value, const std::vector<std::string>&, const char*) override {
      if (const Entry* e = given(key)) value = e->text;
    }
    void optionalNumber(const char* key, std::optional<double>& value, const Range&, const char*) override {
      if (const Entry* e = given(key)) value = std::stod(e->text);
    }
    void flag(const char* key, bool& value, const char*) override {
      if (const Entry* e = given(key)) value = e->on;
    }

   private:
    const Entry* given(const char* key) const {
      const auto it = o_.entries_.find(full(key));
      return it != o_.entries_.end() && it->second->option->count() > 0 ? it->second.get() : nullptr;
    }
    const DeclaredOptions& o_;
  };

  // shared_ptr: CLI11 keeps a reference to each Entry's text for the app's lifetime.
  std::map<std::string, std::shared_ptr<Entry>> entries_;
};

}  // namespace gapf::pipeline
