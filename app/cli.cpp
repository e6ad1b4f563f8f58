#include "app/cli.h"

#include <cmath>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <unistd.h>

namespace tactile::cli {

std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}

Registrar::Registrar(std::string name, std::string summary, std::function<int(int, char**)> run) {
  registry().push_back({std::move(name), std::move(summary), std::move(run)});
}

ArgParser::ArgParser(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)), synopsis_(std::move(synopsis)),
      description_(std::move(description)) {}

ArgParser& ArgParser::flag(const std::string& name, const std::string& help, bool* out) {
  opts_.push_back({name, "", help, [out](const std::string&) { *out = true; }, true});
  return *this;
}

ArgParser& ArgParser::option(const std::string& name, const std::string& metavar,
                             const std::string& help, std::string* out) {
  opts_.push_back({name, metavar, help, [out](const std::string& v) { *out = v; }});
  return *this;
}

ArgParser& ArgParser::option(const std::string& name, const std::string& metavar,
                             const std::string& help, double* out) {
  opts_.push_back({name, metavar, help, [out, name](const std::string& v) {
                     try {
                       size_t used = 0;
                       *out = std::stod(v, &used);
                       if (used != v.size() || !std::isfinite(*out)) throw std::invalid_argument(v);
                     } catch (const std::exception&) {
                       throw UsageError(name + " expects a finite number, got '" + v + "'");
                     }
                   }});
  return *this;
}

ArgParser& ArgParser::option(const std::string& name, const std::string& metavar,
                             const std::string& help, int* out) {
  opts_.push_back({name, metavar, help, [out, name](const std::string& v) {
                     try {
                       size_t used = 0;
                       *out = std::stoi(v, &used);
                       if (used != v.size()) throw std::invalid_argument(v);
                     } catch (const std::exception&) {
                       throw UsageError(name + " expects a whole number, got '" + v + "'");
                     }
                   }});
  return *this;
}

ArgParser& ArgParser::multi(const std::string& name, const std::string& metavar,
                            const std::string& help, std::vector<std::string>* out,
                            bool split_commas) {
  opts_.push_back({name, metavar, help, [out, split_commas](const std::string& v) {
                     if (!split_commas) {
                       out->push_back(v);
                       return;
                     }
                     std::stringstream ss(v);
                     std::string item;
                     while (std::getline(ss, item, ','))
                       if (!item.empty()) out->push_back(item);
                   }});
  return *this;
}

ArgParser& ArgParser::positional(const std::string& name, const std::string& help, std::string* out,
                                 bool required) {
  pos_.push_back({name, help, out, required});
  return *this;
}

bool ArgParser::given(const std::string& name) const {
  for (const auto& o : opts_)
    if (o.name == name) return o.seen;
  return false;
}

bool ArgParser::parse(int argc, char** argv) {
  size_t next_pos = 0;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a, value;
      bool has_value = false;
      if (auto eq = a.find('='); eq != std::string::npos) {
        name = a.substr(0, eq);
        value = a.substr(eq + 1);
        has_value = true;
      }
      auto it =
          std::find_if(opts_.begin(), opts_.end(), [&](const Opt& o) { return o.name == name; });
      if (it == opts_.end()) throw UsageError("unknown option " + name);
      if (it->is_flag) {
        if (has_value) throw UsageError(name + " takes no value");
        it->set("");
      } else {
        if (!has_value) {
          if (i + 1 >= argc) throw UsageError(name + " needs a value (" + it->metavar + ")");
          value = argv[++i];
        }
        it->set(value);
      }
      it->seen = true;
      continue;
    }
    if (next_pos >= pos_.size()) throw UsageError("unexpected argument '" + a + "'");
    *pos_[next_pos++].out = a;
  }
  for (size_t k = next_pos; k < pos_.size(); ++k)
    if (pos_[k].required) throw UsageError("missing argument " + pos_[k].name);
  return true;
}

std::string ArgParser::help() const {
  std::ostringstream o;
  o << "usage: tactile " << command_ << " " << synopsis_ << "\n";
  if (!description_.empty()) o << "\n" << description_ << "\n";
  if (!pos_.empty()) {
    o << "\narguments:\n";
    for (const auto& p : pos_) {
      std::string left = "  " + p.name;
      o << left << std::string(left.size() < 28 ? 28 - left.size() : 1, ' ') << p.help << "\n";
    }
  }
  o << "\noptions:\n";
  for (const auto& op : opts_) {
    std::string left = "  " + op.name + (op.metavar.empty() ? "" : " " + op.metavar);
    o << left << std::string(left.size() < 28 ? 28 - left.size() : 1, ' ') << op.help << "\n";
  }
  o << "  --help                    show this help\n";
  return o.str();
}

static double now_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings)
    std::fprintf(stderr, "warning: %s\n", w.c_str());
}

ProgressBar::ProgressBar(std::string label, bool quiet)
    : label_(std::move(label)), quiet_(quiet), tty_(isatty(2)), start_(now_seconds()) {}

ProgressBar::~ProgressBar() {
  finish();
}

bool ProgressBar::update(double fraction, const std::string& stage) {
  if (quiet_) return true;
  fraction = std::clamp(fraction, 0.0, 1.0);
  double elapsed = now_seconds() - start_;
  double eta = fraction > 0.01 ? elapsed * (1 - fraction) / fraction : 0;
  char line[256];
  int width = 30, filled = int(fraction * width + 0.5);
  std::snprintf(line, sizeof line, "%s [%s%s] %3d%% %s  %.1fs elapsed, ETA %.1fs", label_.c_str(),
                std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                int(fraction * 100 + 0.5), stage.c_str(), elapsed, eta);
  if (tty_) {
    std::fprintf(stderr, "\r%-110s", line);
    std::fflush(stderr);
  } else {
    int tenth = int(fraction * 10);
    if (tenth != last_tenth_) {
      last_tenth_ = tenth;
      std::fprintf(stderr, "%s\n", line);
    }
  }
  return true;
}

ProgressFn ProgressBar::callback() {
  return [this](double f, const std::string& s) { return update(f, s); };
}

void ProgressBar::finish() {
  if (done_ || quiet_) return;
  done_ = true;
  if (tty_) std::fprintf(stderr, "\n");
}

} // namespace tactile::cli
