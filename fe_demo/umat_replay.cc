// microplast-fe-umat-replay: replays UMAT calls recorded by fe_demo
// (Debug/UMAT call log) through umat_ of a shared library, outside the FE
// host, to tell a failure of the material on an exact input from a failure
// of the host's global Newton.
//
//   microplast-fe-umat-replay --calls umat_calls.csv [--library libmicroplast_umat.so]
//       [--prop INDEX=VALUE ...] [--attempt A] [--iteration I] [--fd 1e-7] [--out replay.csv]
//   microplast-fe-umat-replay --calls umat_calls.csv --active-set [--plastic-statev eps_v_p,eps_q_p]
//       [--out active_set.csv]
//
// --active-set (no UMAT call): per increment attempt and Newton iteration, how
// many points were plastic (a recorded call changed one of the named STATEV,
// looked up with the library's microplast_umat_statev_name) and how many
// changed between elastic and plastic since the previous iteration (flips).
//
// For every selected call: the call again with the recorded inputs (STRESS,
// STRAN, DSTRAN, STATEV, DTIME, PROPS, CMNAME; PROPS may be changed one entry
// at a time with --prop, 1-based, e.g. --prop 15=0 for the implicit
// integrator of the microstructural model), its status, local iterations or
// substeps, PNEWDT, and the largest difference to the recorded output (0 if
// the library is the one fe_demo used and nothing was changed). With --fd H:
// the central-difference derivative of the returned stress with respect to
// each in-plane DSTRAN component (step H), against the returned DDSDDE:
// fd_tangent_error = max_j |(S(e + H e_j) - S(e - H e_j))/(2H) - DDSDDE e_j|
// / max |DDSDDE| over the in-plane block, and the same for steps 10 H and
// 100 H (a tangent that is right but a stress that is not smooth in DSTRAN
// shows an error that depends on H). Output: one CSV row per call (--out),
// and a summary on stdout.
#include <dlfcn.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "umat_call.hpp"

#include "microplast/support/csv.hpp"
#include "microplast/support/atomic_file.hpp"
#include "microplast/support/error.hpp"

namespace microplast::fe
{
  namespace
  {

    struct Library
    {
      void        *handle = nullptr;
      UmatFunction umat   = nullptr;
      int (*nstatv)(const char *) = nullptr;
      explicit Library(const std::string &path)
      {
        handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (handle == nullptr)
          throw InputError(path, "--library", std::string("cannot be loaded: ") + dlerror());
        umat   = reinterpret_cast<UmatFunction>(dlsym(handle, "umat_"));
        nstatv = reinterpret_cast<int (*)(const char *)>(dlsym(handle, "microplast_umat_nstatv"));
        if (umat == nullptr)
          throw InputError(path, "--library", "does not export umat_");
      }
      ~Library() { dlclose(handle); }
      Library(const Library &) = delete;
      Library &operator=(const Library &) = delete;
    };

    struct Call
    {
      std::array<double, 4> stress{}, stran{}, dstran{};
      std::vector<double>   statev;
      double                dtime = 1, t = 0;
      int                   noel = 1, npt = 1, kinc = 1;
    };

    struct Outcome
    {
      std::array<double, 4> stress{};
      std::vector<double>   statev;
      std::array<double, 16> ddsdde{};
      double                pnewdt = 1e30;
    };

    Outcome call_umat(const Library &lib, const Call &c, const std::string &cmname, const std::vector<double> &props,
                      const std::array<double, 4> &dstran)
    {
      Outcome o;
      o.stress = c.stress;
      o.statev = c.statev;
      PlaneStrainUmatCall call;
      call.stress        = o.stress.data();
      call.statev        = o.statev.data();
      call.ddsdde        = o.ddsdde.data();
      call.stran         = c.stran.data();
      call.dstran        = dstran.data();
      call.t_start       = c.t - c.dtime;
      call.dtime         = c.dtime;
      call.props         = props.data();
      call.nprops        = int(props.size());
      call.nstatv        = int(o.statev.size());
      call.cmname        = cmname.c_str();
      call.cmname_length = cmname.size();
      call.celent        = 0.1;
      call.noel          = c.noel;
      call.npt           = c.npt;
      call.kstep         = 2;
      call.kinc          = c.kinc;
      o.pnewdt           = call_plane_strain(lib.umat, call);
      return o;
    }

    std::vector<double> parse_list(const std::string &s)
    {
      std::vector<double> out;
      std::stringstream in(s);
      std::string item;
      while (std::getline(in, item, ','))
        out.push_back(std::stod(item));
      return out;
    }

    // Central-difference tangent error (in-plane block 11, 22, 12) at step h.
    double fd_tangent_error(const Library &lib, const Call &c, const std::string &cmname,
                            const std::vector<double> &props, const Outcome &base, double h)
    {
      static const int in_plane[3] = {0, 1, 3};
      double scale = 0, err = 0;
      for (int i : in_plane)
        for (int j : in_plane)
          scale = std::max(scale, std::abs(base.ddsdde[std::size_t(i + 4 * j)]));
      if (!std::isfinite(scale))
        return 1e300;
      for (int j : in_plane)
        {
          std::array<double, 4> plus = c.dstran, minus = c.dstran;
          plus[std::size_t(j)] += h;
          minus[std::size_t(j)] -= h;
          const Outcome a = call_umat(lib, c, cmname, props, plus), b = call_umat(lib, c, cmname, props, minus);
          if (a.pnewdt < 1 || b.pnewdt < 1)
            return 1e300;
          for (int i : in_plane)
            {
              const double fd = (a.stress[std::size_t(i)] - b.stress[std::size_t(i)]) / (2 * h);
              const double e  = std::abs(fd - base.ddsdde[std::size_t(i + 4 * j)]);
              if (!std::isfinite(e)) // (std::max would pass over a NaN)
                return 1e300;
              err = std::max(err, e);
            }
        }
      return scale > 0 ? err / scale : 1e300;
    }

    int run(int argc, char **argv)
    {
      CLI::App app{"Replay UMAT calls recorded by microplast-fe-biaxial (Debug/UMAT call log)"};
      std::string calls_file, library_path =
#ifdef MICROPLAST_FE_DEFAULT_UMAT
                                MICROPLAST_FE_DEFAULT_UMAT;
#else
                                "";
#endif
      std::vector<std::string> prop_changes;
      int                      attempt = -1, iteration = -1;
      double                   fd_step = 0;
      std::string              out;
      app.add_option("--calls", calls_file, "CSV written by Debug/UMAT call log")->required();
      app.add_option("--library", library_path, "shared library exporting umat_");
      app.add_option("--prop", prop_changes, "INDEX=VALUE: change PROPS(INDEX) (1-based) for the replay");
      app.add_option("--attempt", attempt, "replay only this increment attempt (column attempt)");
      app.add_option("--iteration", iteration, "replay only this Newton iteration (column iteration)");
      app.add_option("--fd", fd_step, "central-difference step in DSTRAN for the tangent check (0: off)");
      app.add_option("--out", out, "CSV with one row per replayed call (--active-set: per iteration)")
          ->check(microplast::output_file_problem);
      bool active_set = false;
      std::string plastic_names = "eps_v_p,eps_q_p";
      app.add_flag("--active-set", active_set, "count elastic/plastic points and flips per Newton iteration");
      app.add_option("--plastic-statev", plastic_names, "STATEV names whose change marks a plastic call");
      try
        {
          microplast::refuse_empty_arguments<CLI::ValidationError>(argc, argv);
          app.parse(argc, argv);
        }
      catch (const CLI::ParseError &e)
        {
          return command_line_exit_code(app, e);
        }
      const CsvTable calls = CsvTable::read(calls_file);
      const auto &comments = calls.comments();
      auto comment = [&](const std::string &key) {
        const auto it = comments.find(key);
        if (it == comments.end())
          throw InputError(calls_file, key, "missing '# " + key + ":' header line (not a Debug/UMAT call log?)");
        return it->second;
      };
      const std::string cmname = comment("cmname");
      std::vector<double> props = parse_list(comment("props"));
      std::vector<std::pair<std::size_t, double>> changes; // --prop, validated against PROPS
      for (const std::string &change : prop_changes)
        {
          const auto eq = change.find('=');
          std::size_t index = 0;
          double value = 0;
          try
            {
              index = std::stoul(change.substr(0, eq));
              value = std::stod(change.substr(eq + 1));
            }
          catch (...)
            {
              index = 0;
            }
          if (eq == std::string::npos || index < 1 || index > props.size())
            throw InputError("command line", "--prop",
                             "'" + change + "' is not INDEX=VALUE with INDEX in [1, " + std::to_string(props.size()) + "]");
          changes.emplace_back(index - 1, value);
        }
      for (const auto &[i, value] : changes)
        props[i] = value;
      // A log with the held first shear increment (fe_demo: the step error control off in it) names
      // those calls in its props_held column and their PROPS in '# props_held:'; --prop changes both.
      std::vector<double> props_held;
      if (calls.has_column("props_held") && comments.count("props_held"))
        {
          props_held = parse_list(comments.at("props_held"));
          for (const auto &[i, value] : changes)
            if (i < props_held.size())
              props_held[i] = value;
        }
      const Library lib(library_path);
      const std::size_t nstatv = std::stoul(comment("nstatv"));
      if (active_set)
        {
          auto statev_name = reinterpret_cast<int (*)(const char *, int, char *, int)>(
            dlsym(lib.handle, "microplast_umat_statev_name"));
          std::vector<std::size_t> watched;
          std::stringstream names(plastic_names);
          std::string name;
          while (std::getline(names, name, ','))
            for (std::size_t i = 0; statev_name != nullptr && i < nstatv; ++i)
              {
                char buffer[64] = {0};
                if (statev_name(cmname.c_str(), int(i), buffer, int(sizeof buffer)) == 0 && name == buffer)
                  watched.push_back(i);
              }
          if (watched.empty())
            throw InputError("command line", "--plastic-statev",
                             "none of '" + plastic_names + "' is a STATEV name of '" + cmname + "' in " + library_path);
          CsvTable t({"attempt", "iteration", "dtime", "points", "plastic", "elastic", "flips"});
          t.set_comment("source", std::filesystem::path(calls_file).filename().string());
          t.set_comment("plastic", "a call changed STATEV " + plastic_names);
          std::map<std::pair<int, int>, bool> previous, current; // (noel, npt) -> plastic
          int attempt_now = -1, iteration_now = -1;
          double dtime_now = 0;
          auto flush = [&]() {
            if (current.empty())
              return;
            double plastic = 0, flips = 0;
            for (const auto &[point, is_plastic] : current)
              {
                plastic += is_plastic ? 1 : 0;
                const auto before = previous.find(point);
                if (before != previous.end() && before->second != is_plastic)
                  flips += 1;
              }
            t.add_row({double(attempt_now), double(iteration_now), dtime_now, double(current.size()), plastic,
                       double(current.size()) - plastic, flips});
            previous = current;
            current.clear();
          };
          for (std::size_t r = 0; r < calls.n_rows(); ++r)
            {
              const int a = int(calls.at(r, "attempt")), it = int(calls.at(r, "iteration"));
              if (a != attempt_now || it != iteration_now)
                {
                  flush();
                  if (a != attempt_now)
                    previous.clear();
                  attempt_now = a;
                  iteration_now = it;
                  dtime_now = calls.at(r, "dtime");
                }
              bool is_plastic = false;
              for (const std::size_t i : watched)
                is_plastic = is_plastic || calls.at(r, "statev_out_" + std::to_string(i + 1)) !=
                                             calls.at(r, "statev_in_" + std::to_string(i + 1));
              current[{int(calls.at(r, "noel")), int(calls.at(r, "npt"))}] = is_plastic;
            }
          flush();
          // one line per attempt: elastic/flips per iteration
          for (std::size_t r = 0; r < t.n_rows(); ++r)
            {
              if (r == 0 || t.at(r, "attempt") != t.at(r - 1, "attempt"))
                std::cout << (r ? "\n" : "") << "attempt " << t.at(r, "attempt") << " (dtime " << t.at(r, "dtime")
                          << ", " << t.at(r, "points") << " points) elastic/flips per iteration:";
              std::cout << " " << t.at(r, "elastic") << "/" << t.at(r, "flips");
            }
          std::cout << "\n";
          if (!out.empty())
            t.write(out);
          return 0;
        }
      const int model_states = lib.nstatv ? lib.nstatv(cmname.c_str()) - 3 : -1;
      const std::size_t status_index = model_states >= 0 ? std::size_t(model_states) + 1 : nstatv;

      CsvTable result({"attempt", "iteration", "noel", "npt", "p_in", "q_over_p_in", "dstran_max", "dstran_v",
                       "status", "substeps", "pnewdt", "recorded_pnewdt", "max_stress_difference",
                       "fd_tangent_error", "fd_tangent_error_10", "fd_tangent_error_100"});
      result.set_comment("source", std::filesystem::path(calls_file).filename().string());
      result.set_comment("library", std::filesystem::path(library_path).filename().string());
      std::map<int, int> by_status;
      std::size_t replayed = 0, cut = 0, differ = 0;
      double worst_fd = 0, worst_fd_10 = 0, worst_fd_100 = 0;
      for (std::size_t r = 0; r < calls.n_rows(); ++r)
        {
          if (attempt >= 0 && int(calls.at(r, "attempt")) != attempt)
            continue;
          if (iteration >= 0 && int(calls.at(r, "iteration")) != iteration)
            continue;
          Call c;
          for (int i = 0; i < 4; ++i)
            {
              c.stress[std::size_t(i)] = calls.at(r, "stress_in_" + std::to_string(i + 1));
              c.stran[std::size_t(i)]  = calls.at(r, "stran_" + std::to_string(i + 1));
              c.dstran[std::size_t(i)] = calls.at(r, "dstran_" + std::to_string(i + 1));
            }
          for (std::size_t i = 0; i < nstatv; ++i)
            c.statev.push_back(calls.at(r, "statev_in_" + std::to_string(i + 1)));
          c.dtime = calls.at(r, "dtime");
          c.t     = calls.at(r, "t");
          c.noel  = int(calls.at(r, "noel"));
          c.npt   = int(calls.at(r, "npt"));
          c.kinc  = int(calls.at(r, "kinc"));
          const bool held = !props_held.empty() && calls.at(r, "props_held") == 1;
          const std::vector<double> &call_props = held ? props_held : props;
          const Outcome o = call_umat(lib, c, cmname, call_props, c.dstran);
          // A non-finite returned stress counts as 1e300, as the call log
          // records one: a NaN is then no "0 difference" (std::max would pass
          // over it), and a NaN the host saw and the replay reproduces is.
          double diff = 0;
          for (int i = 0; i < 4; ++i)
            {
              const double s = std::isfinite(o.stress[std::size_t(i)]) ? o.stress[std::size_t(i)] : 1e300;
              diff = std::max(diff, std::abs(s - calls.at(r, "stress_out_" + std::to_string(i + 1))));
            }
          const double p = -(c.stress[0] + c.stress[1]) / 2,
                       q = std::sqrt(std::pow(c.stress[0] - c.stress[1], 2) + 4 * c.stress[3] * c.stress[3]);
          double dmax = 0;
          for (double d : c.dstran)
            dmax = std::max(dmax, std::abs(d));
          // the status slot holds a small whole number; anything else (NaN, out of int's range:
          // a converting cast would be undefined) is reported as -2, "not a status"
          const double status_slot = status_index < nstatv ? o.statev[status_index] : -1.0;
          const int status = std::isfinite(status_slot) && std::abs(status_slot) < 1e6 && status_slot == std::floor(status_slot)
                                 ? int(status_slot)
                                 : -2;
          double substeps = status_index + 1 < nstatv ? o.statev[status_index + 1] : -1;
          if (!std::isfinite(substeps))
            substeps = 1e300; // (as the call log records a non-finite STATEV)
          double fd = 0, fd10 = 0, fd100 = 0;
          if (fd_step > 0 && o.pnewdt >= 1)
            {
              fd    = fd_tangent_error(lib, c, cmname, call_props, o, fd_step);
              fd10  = fd_tangent_error(lib, c, cmname, call_props, o, 10 * fd_step);
              fd100 = fd_tangent_error(lib, c, cmname, call_props, o, 100 * fd_step);
              worst_fd     = std::max(worst_fd, fd);
              worst_fd_10  = std::max(worst_fd_10, fd10);
              worst_fd_100 = std::max(worst_fd_100, fd100);
            }
          result.add_row({calls.at(r, "attempt"), calls.at(r, "iteration"), double(c.noel), double(c.npt), p,
                          p > 0 ? q / p : 0.0, dmax, -(c.dstran[0] + c.dstran[1] + c.dstran[2]), double(status),
                          substeps, std::min(o.pnewdt, 1e30), calls.at(r, "pnewdt"), diff, fd, fd10, fd100});
          ++replayed;
          ++by_status[status];
          if (o.pnewdt < 1)
            ++cut;
          if (diff > 0)
            ++differ;
        }
      std::cout << "replayed " << replayed << " calls of " << calls_file << " through " << library_path << "\n"
                << "  PNEWDT < 1: " << cut << "; stress differs from the recorded output: " << differ << "\n";
      for (const auto &[status, n] : by_status)
        std::cout << "  status " << status << ": " << n << " calls\n";
      if (fd_step > 0)
        std::cout << "  largest relative tangent error (central differences, steps " << fd_step << ", "
                  << 10 * fd_step << ", " << 100 * fd_step << "): " << worst_fd << ", " << worst_fd_10 << ", "
                  << worst_fd_100 << "\n";
      if (!out.empty())
        {
          result.write(out);
          std::cout << "  wrote " << out << "\n";
        }
      return 0;
    }
  } // namespace
} // namespace microplast::fe

int main(int argc, char **argv)
{
  try
    {
      return microplast::fe::run(argc, argv);
    }
  catch (const microplast::InputError &e)
    {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
  catch (const std::exception &e)
    {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
}
