#include "map_writer.hpp"

#include <fstream>
#include <string>

#include "rdv/common/error.hpp"

namespace rdv::planner_node {

using nlohmann::json;

namespace {

std::ofstream open(const std::filesystem::path& p) {
  std::ofstream f(p);
  if (!f) throw InputError("cannot write " + p.string());
  f.precision(10);
  return f;
}

}  // namespace

void write_route_map(const std::filesystem::path& dir, const common::World& w, const json& summary) {
  std::filesystem::create_directories(dir);
  const auto& sc = w.scenario;
  const auto& g = w.graph;
  {
    auto f = open(dir / "road.dat");
    for (const auto& e : sc.road_edges) {
      f << g.xy(e.a).x << ' ' << g.xy(e.a).y << '\n' << g.xy(e.b).x << ' ' << g.xy(e.b).y << "\n\n";
    }
  }
  {
    auto f = open(dir / "tasks.dat");
    for (int k = 0; k <= sc.legs(); ++k) f << sc.tour_point(k).x << ' ' << sc.tour_point(k).y << ' ' << k << '\n';
  }
  const json& events = summary.at("events");
  bool any_rendezvous = false;
  for (const auto& e : events) any_rendezvous = any_rendezvous || e.at("rendezvous").is_object();
  {
    auto f = open(dir / "flown.dat");
    auto rdv = open(dir / "rendezvous.dat");
    auto ugv = open(dir / "ugv.dat");
    const bool depleted = summary.value("outcome", "") == "uav_depleted";
    for (std::size_t i = 0; i < events.size(); ++i) {
      const json& e = events[i];
      const int k = e.at("k").get<int>();
      const bool last = i + 1 == events.size();
      f << sc.tour_point(k).x << ' ' << sc.tour_point(k).y << '\n';
      if (e.at("rendezvous").is_object()) {
        const json& r = e["rendezvous"];
        f << r.at("x").get<double>() << ' ' << r.at("y").get<double>() << '\n';
        rdv << r.at("x").get<double>() << ' ' << r.at("y").get<double>() << " \"" << r.at("node").get<std::string>()
            << " (k=" << k << ")\"\n";
        const json& u = e.at("ugv");
        ugv << u.at("x").get<double>() << ' ' << u.at("y").get<double>() << '\n';
        for (const auto& n : r.at("ugv_path")) {
          const int idx = sc.node_index(n.get<std::string>());
          if (idx >= 0) ugv << g.xy(idx).x << ' ' << g.xy(idx).y << '\n';
        }
        ugv << '\n';
      }
      if (last && depleted && summary.contains("uav") && summary["uav"].contains("final_x")) {
        f << summary["uav"]["final_x"].get<double>() << ' ' << summary["uav"]["final_y"].get<double>() << '\n';
      } else if (!(last && depleted)) {
        f << sc.tour_point(k + 1).x << ' ' << sc.tour_point(k + 1).y << '\n';
      }
    }
  }
  {
    auto f = open(dir / "route.gp");
    const std::string d = dir.string();
    const std::string png = (dir.parent_path() / "route.png").string();
    char title[256];
    std::snprintf(title, sizeof title, "%s: %s, %.1f s, %d rendezvous (seed %llu, delta %g)", sc.name.c_str(),
                  summary.value("outcome", "?").c_str(),
                  summary.contains("total_time_s") && summary["total_time_s"].is_number() ? summary["total_time_s"].get<double>() : 0.0,
                  summary.value("rendezvous_count", 0), static_cast<unsigned long long>(summary.value("seed", 0ULL)),
                  summary.value("delta", 0.0));
    f << "# Route map of the mission flown; run: gnuplot " << d << "/route.gp\n"
      << "set terminal pngcairo size 1200,900 noenhanced\n"
      << "set output '" << png << "'\n"
      << "set title '" << title << "'\n"
      << "set size ratio -1\nset key outside right\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
      << "plot '" << d << "/road.dat' w l lc rgb '#bbbbbb' lw 2 t 'road network', \\\n"
      << "     '" << d << "/tasks.dat' w p pt 7 ps 1.2 lc rgb '#1f77b4' t 'UAV task points', \\\n"
      << "     '" << d << "/tasks.dat' u 1:2:(sprintf('%d',$3)) w labels offset 0.8,0.8 font ',8' notitle, \\\n"
      << "     '" << d << "/flown.dat' w l lc rgb '#1f77b4' lw 1.5 t 'UAV route flown'";
    if (any_rendezvous)
      f << ", \\\n"
        << "     '" << d << "/ugv.dat' w l lc rgb '#2ca02c' lw 2.5 t 'UGV detours', \\\n"
        << "     '" << d << "/rendezvous.dat' u 1:2 w p pt 5 ps 1.8 lc rgb '#d62728' t 'rendezvous', \\\n"
        << "     '" << d << "/rendezvous.dat' u 1:2:3 w labels offset 0,-1.2 font ',8' notitle";
    f << "\n";
  }
}

}  // namespace rdv::planner_node
