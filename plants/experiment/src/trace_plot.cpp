#include "syntune/experiment/trace_plot.hpp"

#include <charconv>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "syntune/core/errors.hpp"
#include "syntune/core/line_envelope.hpp"
#include "syntune/experiment/trace_csv.hpp"
#include "syntune/io/gnuplot.hpp"

namespace syntune {

void write_curve_block(std::ostream& script, const std::string& name, const Trace& trace,
                       std::span<const double> values) {
  if (values.size() != trace.row_count())
    throw std::invalid_argument("write_curve_block: " + std::to_string(values.size()) +
                                " values for a trace of " + std::to_string(trace.row_count()) +
                                " rows");
  script << name << " << EOD\n";
  char buf[64];
  for (const std::size_t r : line_envelope(values, kTracePlotBuckets)) {
    char* p = std::to_chars(buf, buf + 31, trace.at(r, 0)).ptr;
    *p++ = ',';
    p = std::to_chars(p, buf + 63, values[r]).ptr;
    *p++ = '\n';
    script.write(buf, p - buf);
  }
  script << "EOD\n";
}

std::string CurveBlocks::add(const Trace& trace, std::span<const double> values) {
  const std::string name = "$curve" + std::to_string(++count_);
  write_curve_block(script_, name, trace, values);
  return name + " using 1:2 ";
}

std::vector<double> trace_output(const Trace& trace, const ChannelColumns& channel) {
  std::vector<double> y(trace.row_count());
  for (std::size_t r = 0; r < y.size(); ++r)
    y[r] = trace.at(r, channel.ref) + trace.at(r, channel.e);
  return y;
}

namespace {

// plot_run of `trace`; `source` names it in errors.
std::vector<std::filesystem::path> plot_trace(const Experiment& ex, const Trace& trace,
                                              const std::filesystem::path& out_dir,
                                              const std::filesystem::path& source) {
  namespace fs = std::filesystem;
  const fs::path folder = out_dir.empty() ? fs::path(".") : out_dir;
  if (trace.row_count() == 0) throw std::runtime_error(source.string() + ": no data row to plot");
  const PlantShape& shape = ex.plant->shape();
  const CsvHeader header = csv_header_of(trace.columns());
  const std::string title = ex.name + " (" + ex.controller->name + ")";

  std::ostringstream gp;
  gp << trace_plot_preamble();
  CurveBlocks blocks(gp);
  const auto curve = [&](const std::vector<double>& values) { return blocks.add(trace, values); };
  const auto column = [&](std::size_t c) { return trace.column_values(c); };
  const std::vector<std::string> png_names =
      plot_file_names("tracking_", shape.output_names, ".png");
  const std::vector<ChannelColumns> columns = trace_channel_columns(shape, header, source);
  for (std::size_t j = 0; j < shape.output_names.size(); ++j) {
    const std::string& y = shape.output_names[j];
    const std::size_t ref = columns[j].ref, e = columns[j].e;
    // y itself: its state column, or the measured output ref + e when no state bears its name
    std::optional<std::size_t> state;
    for (std::size_t k = 0; k < shape.state_names.size(); ++k) {
      if (shape.state_names[k] == y && header.fields[k + 1] == y) state = k + 1;
    }
    const std::vector<double> y_values = state ? column(*state) : trace_output(trace, columns[j]);
    const std::string reference = curve(column(ref)), output = curve(y_values);
    gp << "set output " << gnuplot_string(png_names[j]) << "\n"
       << "set multiplot layout 2,1 title " << gnuplot_string(title) << " noenhanced\n"
       << "set ylabel " << gnuplot_string(y) << " noenhanced\n"
       << "plot " << reference << "with lines lw 2 dt 2 title 'reference', " << output
       << "with lines lw 1.5 title " << gnuplot_string(y) << " noenhanced\n";
    const std::string error = curve(column(e));
    gp << "set ylabel " << gnuplot_string("error " + y) << " noenhanced\n"
       << "plot " << error << "with lines title " << gnuplot_string("e = " + y + " - ref")
       << " noenhanced\n"
       << "unset multiplot\n";
  }
  gp << "set output 'control.png'\n"
     << "set multiplot layout " << shape.input_names.size() << ",1 title "
     << gnuplot_string(title + ": control signals") << " noenhanced\n";
  for (std::size_t j = 0; j < shape.input_names.size(); ++j) {
    const std::string& u = shape.input_names[j];
    const std::string input = curve(column(columns[j].input));
    gp << "set ylabel " << gnuplot_string(u) << " noenhanced\n"
       << "plot " << input << "with lines title " << gnuplot_string(u) << " noenhanced\n";
  }
  gp << "unset multiplot\nset output\n";

  run_gnuplot(folder / "plot.gnuplot", gp.str());
  return trace_plot_pngs(out_dir, png_names);
}

}  // namespace

std::vector<std::filesystem::path> trace_plot_pngs(const std::filesystem::path& out_dir,
                                                   const std::vector<std::string>& tracking_names) {
  std::vector<std::filesystem::path> pngs;
  for (const std::string& name : tracking_names) pngs.push_back(out_dir / name);
  pngs.push_back(out_dir / "control.png");
  return pngs;
}

std::vector<std::filesystem::path> plot_run(const Experiment& ex, const Trace& trace,
                                            const std::filesystem::path& out_dir) {
  return plot_trace(ex, trace, out_dir,
                    (out_dir.empty() ? std::filesystem::path(".") : out_dir) / "trace.csv");
}

std::vector<std::filesystem::path> plot_run(const Experiment& ex,
                                            const std::filesystem::path& trace_csv,
                                            const std::filesystem::path& out_dir) {
  return plot_trace(ex, read_trace_csv(trace_csv), out_dir, trace_csv);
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
