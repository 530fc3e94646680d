#include "frame_time_chart.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "largesteps/engine/run_statistics.h"

namespace largesteps::tools {

std::filesystem::path findExecutable(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::stringstream folders(path);
  std::string folder;
  while (std::getline(folders, folder, ':')) {
    if (folder.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(folder) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

ChartResult writeFrameTimeChart(const std::vector<cloth::FrameProfile>& frames,
                                const std::filesystem::path& directory, const std::string& title) {
  const std::filesystem::path data = directory / "frame_times.dat";
  const std::filesystem::path script = directory / "frame_times.gp";
  const std::filesystem::path image = directory / "frame_times.png";
  std::vector<double> cpu;
  {
    std::ofstream file(data);
    if (!file) throw std::runtime_error("cannot write " + data.string());
    file << "# frame forces assembly solve integrate collide other cpu (ms)\n";
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const cloth::FrameProfile& f = frames[k];
      const double stages = f.msForces + f.msAssembly + f.msSolve + f.msIntegrate + f.msCollide;
      file << k + 1 << ' ' << f.msForces << ' ' << f.msAssembly << ' ' << f.msSolve << ' '
           << f.msIntegrate << ' ' << f.msCollide << ' ' << std::max(0.0, f.msTotal - stages)
           << ' ' << f.cpuMsTotal << '\n';
      cpu.push_back(f.cpuMsTotal);
    }
    if (!file) throw std::runtime_error("cannot write " + data.string());
  }
  const double median = engine::quantile(cpu, 0.5);
  const double p95 = engine::quantile(cpu, 0.95);
  {
    std::ofstream file(script);
    if (!file) throw std::runtime_error("cannot write " + script.string());
    // Stacked boxes per frame: each stage's box reaches the sum of it and the stages before
    // it, drawn tallest first so each shorter one covers the bottom of the one before.
    char medianText[64], p95Text[64];
    std::snprintf(medianText, sizeof medianText, "CPU median %.2f ms", median);
    std::snprintf(p95Text, sizeof p95Text, "CPU p95 %.2f ms", p95);
    const char* names[] = {"forces", "assembly", "solve", "integrate", "collide", "other"};
    const char* colours[] = {"#4e79a7", "#f28e2b", "#59a14f", "#b07aa1", "#e15759", "#bab0ac"};
    file << "set terminal pngcairo size 1200,500 font 'sans,10'\n"
         << "set output '" << image.string() << "'\n"
         << "set title '" << title << "'\n"
         << "set xlabel 'frame'\nset ylabel 'ms (wall-clock stages; CPU line)'\n"
         << "set key outside right top vertical\n"
         << "set style fill solid 0.85 noborder\nset boxwidth 0.9 relative\n"
         << "set grid ytics\nset xtics out nomirror\nset yrange [0:*]\n"
         << "set xrange [0.5:" << static_cast<double>(frames.size()) + 0.5 << "]\n"
         << "set arrow from graph 0, first " << median << " to graph 1, first " << median
         << " nohead dt 2 lc rgb '#333333'\n"
         << "set label '" << medianText << "' at graph 0.99, first " << median
         << " right offset 0,-0.7 font ',9'\n"
         << "set arrow from graph 0, first " << p95 << " to graph 1, first " << p95
         << " nohead dt 3 lc rgb '#aa0000'\n"
         << "set label '" << p95Text << "' at graph 0.99, first " << p95
         << " right offset 0,0.7 font ',9' tc rgb '#aa0000'\n"
         << "plot ";
    for (int stage = 5; stage >= 0; --stage) {
      std::string sum;
      for (int k = 0; k <= stage; ++k) sum += (k > 0 ? "+$" : "$") + std::to_string(k + 2);
      file << (stage == 5 ? "'" + data.string() + "'" : "''") << " using 1:(" << sum
           << ") with boxes lc rgb '" << colours[stage] << "' title '" << names[stage]
           << "', \\\n  ";
    }
    file << "'' using 1:8 with lines lw 1.5 lc rgb 'black' title 'frame CPU'\n";
    if (!file) throw std::runtime_error("cannot write " + script.string());
  }
  const std::filesystem::path gnuplot = findExecutable("gnuplot");
  if (gnuplot.empty()) {
    return {false, "not drawn: gnuplot is not installed (tools/setup installs gnuplot-nox); "
                   "the data and script are in " + directory.string()};
  }
  std::filesystem::remove(image);
  const std::string command = "'" + gnuplot.string() + "' '" + script.string() + "' 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  if (pipe != nullptr) {
    char buffer[256];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  }
  const int status = pipe != nullptr ? ::pclose(pipe) : -1;
  if (status != 0 || !std::filesystem::exists(image)) {
    return {false, "not drawn: gnuplot failed on " + script.string() + ": " + output};
  }
  return {true, image.string()};
}

}  // namespace largesteps::tools
