#include "syntune/experiment/report.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "syntune/core/controllers/fintsc.hpp"
#include "syntune/core/controllers/fintsc_nth.hpp"
#include "syntune/core/design_checks.hpp"

namespace syntune {

namespace {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// Text for the terminal: control characters (line breaks, escape sequences) become '?'.
std::string printable(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return out;
}

// A name that can stand in a file name as it is: 1 to 64 of [A-Za-z0-9_.+-].
bool is_file_token(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '+' || c == '-';
    if (!ok) return false;
  }
  return true;
}

// The FINTSC design checks of a channel law, if it is one.
std::optional<DesignPolynomials> fintsc_polynomials(const ChannelLaw& law) {
  if (const auto* f2 = dynamic_cast<const Fintsc*>(&law)) {
    FintscNGains g;
    g.c = {f2->gains().c1, f2->gains().c2};
    return design_polynomials(g);
  }
  if (const auto* fn = dynamic_cast<const FintscN*>(&law)) return design_polynomials(fn->gains());
  return std::nullopt;
}

nlohmann::json polynomial_json(const std::vector<double>& coefficients) {
  const PolynomialCheck check = check_polynomial(coefficients);
  nlohmann::json roots = nlohmann::json::array();
  for (const auto& r : check.roots) roots.push_back({r.real(), r.imag()});
  return {{"coefficients", coefficients},
          {"roots", roots},
          {"hurwitz", check.hurwitz},
          {"slowest_pole", check.slowest_real_part}};
}

}  // namespace

std::string gnuplot_string(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += ' ';  // a line break would end the command
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::vector<std::string> plot_file_names(const std::string& prefix,
                                         const std::vector<std::string>& names,
                                         const std::string& suffix) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  bool distinct = true;
  for (std::size_t k = 0; k < names.size(); ++k) {
    out.push_back(prefix + (is_file_token(names[k]) ? names[k] : std::to_string(k + 1)) + suffix);
    distinct = seen.insert(out.back()).second && distinct;
  }
  if (!distinct) {
    for (std::size_t k = 0; k < names.size(); ++k) out[k] = prefix + std::to_string(k + 1) + suffix;
  }
  return out;
}

nlohmann::json result_to_json(const Experiment& ex, const SimulationResult& r) {
  nlohmann::json j;
  j["syntune_result"] = 1;
  j["experiment"] = ex.name;
  j["status"] = to_string(r.status);
  j["end_time"] = r.end_time;
  j["reason"] = r.reason;
  const PlantShape& shape = ex.plant->shape();
  nlohmann::json channels = nlohmann::json::array();
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    const ChannelMetrics& m = r.channels[c];
    nlohmann::json ch;
    ch["output"] = shape.output_names[c];
    ch["input"] = shape.input_names[c];
    ch["rmse_e"] = number_or_null(m.rmse_e);
    ch["rmse_de"] = number_or_null(m.rmse_de);
    ch["nmse_percent"] = number_or_null(m.nmse_percent);
    ch["iae"] = number_or_null(m.iae);
    ch["itae"] = number_or_null(m.itae);
    ch["effort"] = number_or_null(m.effort);
    ch["total_variation"] = number_or_null(m.total_variation);
    ch["hf_power_share"] = number_or_null(m.hf_power_share);
    ch["max_abs_u"] = number_or_null(m.max_abs_u);
    ch["time_saturated"] = m.time_saturated;
    ch["convergence_time"] =
        m.convergence_time ? nlohmann::json(*m.convergence_time) : nlohmann::json(nullptr);
    ch["samples"] = m.samples;
    ch["guard_hits"] = r.events[c].guard_hits;
    ch["fuzzy_fallbacks"] = r.events[c].fuzzy_fallbacks;
    if (auto poly = fintsc_polynomials(*ex.controller->laws[c])) {
      ch["design"] = {{"manifold_polynomial", polynomial_json(poly->manifold)},
                      {"paper_polynomial", polynomial_json(poly->paper)}};
    }
    channels.push_back(ch);
  }
  j["channels"] = channels;
  if (!r.plant_events.empty()) {
    nlohmann::json events;
    const auto names = ex.plant->event_names();
    for (std::size_t k = 0; k < names.size(); ++k)
      events[std::string(names[k])] = r.plant_events[k];
    j["plant_events"] = events;
  }
  j["saturated_samples"] = r.saturated_samples;
  if (r.integrator_steps.accepted > 0) {
    j["integrator"] = {{"accepted_steps", r.integrator_steps.accepted},
                       {"rejected_steps", r.integrator_steps.rejected}};
  }
  j["metric_options"] = {{"convergence_band", ex.run_options.metrics.convergence_band},
                         {"chatter_cutoff_hz", ex.run_options.metrics.chatter_cutoff_hz},
                         {"chatter_from", ex.run_options.metrics.chatter_from}};
  j["input"] = ex.document;
  return j;
}

std::string metrics_table(const Experiment& ex, const SimulationResult& r) {
  std::ostringstream os;
  os << printable(ex.name) << ": " << to_string(r.status) << " at t = " << r.end_time << " s";
  if (!r.reason.empty()) os << " (" << printable(r.reason) << ")";
  os << "\n";
  const char* headers[] = {"RMSE e", "RMSE de", "NMSE%",  "IAE",    "effort",
                           "TV(u)",  "HF%",     "max|u|", "t_conv", "guard"};
  os << std::left << std::setw(10) << "channel" << std::right;
  for (const char* h : headers) os << " " << std::setw(10) << h;
  os << "\n";
  const PlantShape& shape = ex.plant->shape();
  auto cell = [&](double v) { os << " " << std::setw(10) << std::setprecision(4) << v; };
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    const ChannelMetrics& m = r.channels[c];
    os << std::left << std::setw(10) << printable(shape.output_names[c]) << std::right;
    for (double v : {m.rmse_e, m.rmse_de, m.nmse_percent, m.iae, m.effort, m.total_variation,
                     100.0 * m.hf_power_share, m.max_abs_u}) {
      cell(v);
    }
    if (m.convergence_time)
      cell(*m.convergence_time);
    else
      os << " " << std::setw(10) << "-";
    os << " " << std::setw(10) << r.events[c].guard_hits << "\n";
  }
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    if (auto poly = fintsc_polynomials(*ex.controller->laws[c])) {
      const PolynomialCheck man = check_polynomial(poly->manifold);
      const PolynomialCheck pap = check_polynomial(poly->paper);
      os << "design " << printable(shape.output_names[c])
         << ": sliding manifold (linearised S' = 0) " << (man.hurwitz ? "Hurwitz" : "NOT Hurwitz")
         << ", slowest pole " << std::setprecision(4) << man.slowest_real_part
         << " 1/s; paper's polynomial " << (pap.hurwitz ? "Hurwitz" : "NOT Hurwitz") << "\n";
    }
  }
  const auto names = ex.plant->event_names();
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (r.plant_events[k] > 0)
      os << "plant event " << names[k] << ": " << r.plant_events[k] << " samples\n";
  }
  for (std::size_t j = 0; j < r.saturated_samples.size(); ++j) {
    if (r.saturated_samples[j] > 0) {
      os << "input " << printable(shape.input_names[j]) << " saturated in "
         << r.saturated_samples[j] << " samples\n";
    }
  }
  return os.str();
}

std::string trace_to_csv(const Trace& trace) {
  std::string out = trace.csv_header();
  out.reserve(out.size() + trace.row_count() * trace.column_count() * 12 + 256);
  char buf[32];
  for (std::size_t r = 0; r < trace.row_count(); ++r) {
    for (std::size_t c = 0; c < trace.column_count(); ++c) {
      if (c) out += ',';
      const int n = std::snprintf(buf, sizeof buf, "%.17g", trace.at(r, c));
      out.append(buf, static_cast<std::size_t>(n));
    }
    out += '\n';
  }
  return out;
}

CsvHeader read_csv_header(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path.string() + ": cannot read");
  const auto malformed = [&](const char* why) {
    return std::runtime_error(path.string() + ": header row is not valid CSV (" + why + ")");
  };
  CsvHeader h;
  std::string field;
  bool quoted = false;  // inside a quoted field
  bool closed = false;  // just after a quoted field's closing quote
  char c;
  while (f.get(c)) {
    if (quoted) {
      if (c == '"' && f.peek() == '"') {
        f.get();
        field += '"';
      } else if (c == '"') {
        quoted = false;
        closed = true;
      } else {
        if (c == '\n') ++h.lines;
        field += c;
      }
    } else if (c == ',' || c == '\n') {
      if (c == '\n' && !field.empty() && field.back() == '\r' && !closed) field.pop_back();
      h.fields.push_back(std::move(field));
      field.clear();
      closed = false;
      if (c == '\n') {
        ++h.lines;
        return h;
      }
    } else if (closed) {
      if (c != '\r' || f.peek() != '\n') throw malformed("text after a closing quote");
    } else if (c == '"') {
      if (!field.empty()) throw malformed("a quote inside an unquoted field");
      quoted = true;
    } else {
      field += c;
    }
  }
  if (quoted) throw malformed("unterminated quoted field");
  if (h.fields.empty() && field.empty() && !closed) throw malformed("empty file");
  h.fields.push_back(std::move(field));
  ++h.lines;
  return h;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  // The temporary file is ours alone: O_EXCL, and a per-process counter so that threads
  // writing the same target never share one. Every failure after it exists removes it.
  static std::atomic<unsigned> counter{0};
  const std::string stem =
      "." + path.filename().string() + ".tmp" + std::to_string(::getpid()) + ".";
  std::filesystem::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = path.parent_path() / (stem + std::to_string(counter.fetch_add(1)));
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    throw std::runtime_error(path.string() + ": cannot write (" + std::strerror(errno) +
                             "; folder not writable?)");
  }
  const auto fail = [&](const char* what, int err) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path.string() + ": " + what + ": " + std::strerror(err));
  };
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, std::min<std::size_t>(left, std::size_t{1} << 30));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed", n < 0 ? errno : EIO);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // on disk before the rename, so a crash leaves the old file or the new, never an empty one
  if (::fsync(fd) != 0 && errno != EINVAL) fail("write failed (fsync)", errno);
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0 && errno != EINTR) fail("write failed (close)", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot replace the file", errno);
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV offset basis
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;  // FNV prime
  }
  return h;
}

std::string fnv1a64_hex(std::string_view bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(bytes)));
  return buf;
}

nlohmann::json file_fingerprint(const std::string& file_name, std::string_view bytes) {
  return {{"file", file_name}, {"bytes", bytes.size()}, {"fnv1a64", fnv1a64_hex(bytes)}};
}

void run_gnuplot(const std::filesystem::path& script_path, const std::string& script) {
  write_file_atomically(script_path, script);
  const std::filesystem::path folder =
      script_path.has_parent_path() ? script_path.parent_path() : std::filesystem::path(".");
  // "./name": a file name that starts with '-' is not taken for an option
  const std::string script_arg = "./" + script_path.filename().string();

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("cannot start gnuplot: no pipe");
  // in the child: cd to the script's folder, stdin from /dev/null, stdout and stderr to us
  posix_spawn_file_actions_t actions;
  int spawned = ::posix_spawn_file_actions_init(&actions);
  if (spawned == 0) spawned = ::posix_spawn_file_actions_addchdir_np(&actions, folder.c_str());
  if (spawned == 0)
    spawned = ::posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  if (spawned == 0) spawned = ::posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  if (spawned == 0) spawned = ::posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  std::string arg0 = "gnuplot", arg1 = "-d";  // -d: read no initialisation file
  std::string arg2 = script_arg;
  char* argv[] = {arg0.data(), arg1.data(), arg2.data(), nullptr};
  pid_t pid = 0;
  if (spawned == 0) spawned = ::posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  ::posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (spawned != 0) {
    ::close(fds[0]);
    throw std::runtime_error(std::string("cannot start gnuplot (is gnuplot-nox installed?): ") +
                             std::strerror(spawned));
  }
  std::string output;
  char buf[512];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0) {
      output.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("gnuplot: lost the child process");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("gnuplot failed (is gnuplot-nox installed?): " + output);
  }
}

std::vector<std::filesystem::path> plot_run(const Experiment& ex,
                                            const std::filesystem::path& trace_csv,
                                            const std::filesystem::path& out_dir) {
  namespace fs = std::filesystem;
  const fs::path folder = out_dir.empty() ? fs::path(".") : out_dir;
  const fs::path data_folder = trace_csv.has_parent_path() ? trace_csv.parent_path() : ".";
  const std::string data_name = trace_csv.filename().string();
  if (!is_file_token(data_name) || !fs::equivalent(data_folder, folder)) {
    throw std::invalid_argument("plot_run: the trace must be a plainly named file in " +
                                folder.string());
  }
  // Columns by number, found in the header as written: no name reaches the script as a
  // column reference, and `skip` passes over the header however many lines it spans.
  const CsvHeader header = read_csv_header(trace_csv);
  const PlantShape& shape = ex.plant->shape();
  const std::string data = gnuplot_string(data_name) + " skip " + std::to_string(header.lines);
  const auto col = [](std::size_t k) { return std::to_string(k + 1); };  // gnuplot's are 1-based
  const std::string title = ex.name + " (" + ex.controller->name + ")";

  std::ostringstream gp;
  gp << trace_plot_preamble();
  const std::vector<std::string> png_names =
      plot_file_names("tracking_", shape.output_names, ".png");
  const std::vector<ChannelColumns> columns = trace_channel_columns(shape, header, trace_csv);
  for (std::size_t j = 0; j < shape.output_names.size(); ++j) {
    const std::string& y = shape.output_names[j];
    const std::size_t ref = columns[j].ref, e = columns[j].e;
    // y itself: its state column, or the measured output ref + e when no state bears its name
    std::string y_using = "($" + col(ref) + "+$" + col(e) + ")";
    for (std::size_t k = 0; k < shape.state_names.size(); ++k) {
      if (shape.state_names[k] == y && header.fields[k + 1] == y) y_using = col(k + 1);
    }
    gp << "set output " << gnuplot_string(png_names[j]) << "\n"
       << "set multiplot layout 2,1 title " << gnuplot_string(title) << " noenhanced\n"
       << "set ylabel " << gnuplot_string(y) << " noenhanced\n"
       << "plot " << data << " using 1:" << col(ref) << " with lines lw 2 dt 2 title 'reference', "
       << data << " using 1:" << y_using << " with lines lw 1.5 title " << gnuplot_string(y)
       << " noenhanced\n"
       << "set ylabel " << gnuplot_string("error " + y) << " noenhanced\n"
       << "plot " << data << " using 1:" << col(e) << " with lines title "
       << gnuplot_string("e = " + y + " - ref") << " noenhanced\n"
       << "unset multiplot\n";
  }
  gp << "set output 'control.png'\n"
     << "set multiplot layout " << shape.input_names.size() << ",1 title "
     << gnuplot_string(title + ": control signals") << " noenhanced\n";
  for (std::size_t j = 0; j < shape.input_names.size(); ++j) {
    const std::string& u = shape.input_names[j];
    gp << "set ylabel " << gnuplot_string(u) << " noenhanced\n"
       << "plot " << data << " using 1:" << col(columns[j].input) << " with lines title "
       << gnuplot_string(u) << " noenhanced\n";
  }
  gp << "unset multiplot\nset output\n";

  run_gnuplot(folder / "plot.gnuplot", gp.str());
  std::vector<fs::path> pngs;
  for (const std::string& name : png_names) pngs.push_back(out_dir / name);
  pngs.push_back(out_dir / "control.png");
  return pngs;
}

std::vector<ChannelColumns> trace_channel_columns(const PlantShape& shape, const CsvHeader& header,
                                                  const std::filesystem::path& file) {
  const auto column = [&](const std::string& name, std::size_t from) {
    for (std::size_t k = from; k < header.fields.size(); ++k) {
      if (header.fields[k] == name) return k;
    }
    throw std::runtime_error(file.string() + ": no column '" + printable(name) + "'");
  };
  std::vector<ChannelColumns> out;
  std::size_t next = 1 + shape.state_names.size();  // the channel blocks follow the states
  for (std::size_t j = 0; j < shape.output_names.size(); ++j) {
    ChannelColumns c;
    c.ref = column(shape.output_names[j] + "_ref", next);
    c.e = column(shape.output_names[j] + "_e", c.ref + 1);
    c.input = column(shape.input_names[j], c.e + 1);
    next = c.input + 1;
    out.push_back(c);
  }
  return out;
}

std::string trace_plot_preamble() {
  return "set datafile separator ','\n"
         "set terminal pngcairo size 1000,700 noenhanced font 'Sans,10'\n"
         "set grid\nset key outside top center horizontal noenhanced\nset xlabel 't [s]'\n";
}

}  // namespace syntune
