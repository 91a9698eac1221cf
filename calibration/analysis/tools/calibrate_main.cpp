// microplast-calibrate: microstructure analysis and the fits that write the
// calibration file (issue 4). Subcommands:
//   run        --manifest DIR/manifest.json --out OUT   all fits, calibration.json, figures
//   figures    --fits FITS --out FIGDIR                 redraw every figure from its CSVs
//   validate   FILE [--copy-to PATH]                    check a calibration file (names the bad field)
//   fabric     SNAPSHOT... --out DIR                    N(alpha), circle / Fourier / fabric fit per snapshot
//   pairs      A B --out DIR                            steady/appearing/disappearing, Delta alpha, theta
//   import-lammps --local F --particles F --out NAME    LAMMPS/LIGGGHTS dumps -> NAME.contacts.csv + NAME.particles.csv
//   synthetic  --out DIR [--seed S]                     a synthetic campaign with known parameters
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "microplast/analysis/calibration_file.hpp"
#include "microplast/analysis/contacts.hpp"
#include "microplast/analysis/fabric.hpp"
#include "microplast/analysis/lammps_dump.hpp"
#include "microplast/analysis/mobilized.hpp"
#include "microplast/analysis/pipeline.hpp"
#include "microplast/analysis/synthetic.hpp"
#include "microplast/support/atomic_file.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/format.hpp"
#include "microplast/analysis/figure.hpp"

namespace fs = std::filesystem;

using namespace microplast;
using namespace microplast::analysis;

int main(int argc, char** argv) {
  CLI::App app{"microplast-calibrate: contact-fabric analysis and calibration (version " +
               std::string(version_string()) + ")"};
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "fit everything from a DEM manifest and write calibration.json, fits/, figures/");
  std::string manifest, out;
  bool no_figures = false, quiet = false;
  double pair_p = 50e3;
  run->add_option("--manifest", manifest, "manifest.json of the DEM runs")->required()->check(CLI::ExistingFile);
  run->add_option("--out", out, "output folder")->required()->check(microplast::output_folder_problem);
  run->add_option("--pair-p", pair_p, "p (Pa) of the shear run used for Figs. 6-9")->check(CLI::PositiveNumber);
  run->add_flag("--no-figures", no_figures, "write CSV only");
  run->add_flag("--quiet", quiet, "no progress messages");

  auto* figs = app.add_subcommand("figures", "redraw every figure from a fits folder");
  std::string fits_dir, fig_out;
  figs->add_option("--fits", fits_dir, "folder with the figure CSVs")->required()->check(CLI::ExistingDirectory);
  figs->add_option("--out", fig_out, "folder for the PNGs")->required()->check(microplast::output_folder_problem);

  auto* val = app.add_subcommand("validate", "validate a calibration file");
  std::string vfile, copy_to;
  val->add_option("file", vfile, "calibration JSON")->required();
  val->add_option("--copy-to", copy_to, "write the validated file here (atomically)")
      ->check(microplast::output_file_problem);

  auto* fab = app.add_subcommand("fabric", "N(alpha) and its fits for contact snapshots");
  std::vector<std::string> fab_files;
  std::string fab_out;
  fab->add_option("snapshots", fab_files, "<name>.contacts.csv files")->required()->check(CLI::ExistingFile);
  fab->add_option("--out", fab_out, "output folder")->required()->check(microplast::output_folder_problem);

  auto* pairs = app.add_subcommand("pairs", "steady / appearing / disappearing contacts between two states");
  std::string pa, pb, pairs_out;
  pairs->add_option("a", pa, "earlier snapshot")->required()->check(CLI::ExistingFile);
  pairs->add_option("b", pb, "later snapshot")->required()->check(CLI::ExistingFile);
  pairs->add_option("--out", pairs_out, "output folder")->required()->check(microplast::output_folder_problem);

  auto* imp = app.add_subcommand("import-lammps", "LAMMPS/LIGGGHTS dump local + particle dump -> project snapshot");
  std::string local, particles, imp_out;
  LammpsImportOptions io;
  imp->add_option("--local", local, "pair dump (dump local)")->required()->check(CLI::ExistingFile);
  imp->add_option("--particles", particles, "particle dump (dump custom id x y radius ...)")->required()->check(CLI::ExistingFile);
  imp->add_option("--out", imp_out, "output name: writes NAME.contacts.csv and NAME.particles.csv")
      ->required()
      ->check([](const std::string& name) { return microplast::output_file_problem(name + ".contacts.csv"); });
  imp->add_option("--id1", io.id1, "local-dump column of the first particle id (name or 1-based index)")->capture_default_str();
  imp->add_option("--id2", io.id2, "column of the second id")->capture_default_str();
  imp->add_option("--fx", io.fx, "column of the pair force x component")->capture_default_str();
  imp->add_option("--fy", io.fy, "column of the pair force y component")->capture_default_str();
  imp->add_option("--force-on", io.force_on, "auto | first | second: particle the dumped force acts on")->capture_default_str();
  imp->add_option("--id-offset", io.id_offset, "subtracted from ids (LAMMPS ids start at 1)")->capture_default_str();
  imp->add_option("--thickness", io.thickness, "out-of-plane length (m): forces are divided by it")->capture_default_str();
  imp->add_option("--timestep", io.timestep, "timestep to import (-1 = last common)")->capture_default_str();

  auto* syn = app.add_subcommand("synthetic", "write a synthetic campaign with known parameters (not DEM)");
  std::string syn_out;
  unsigned long long seed = 1;
  SyntheticCampaign spec;
  syn->add_option("--out", syn_out, "output folder")->required()->check(microplast::output_folder_problem);
  syn->add_option("--seed", seed, "random seed")->capture_default_str();
  // at least 100: the campaign draws distinct contact pairs among the particles (synthetic.cpp)
  syn->add_option("--disks", spec.n_particles, "number of particles")->capture_default_str()->check(CLI::Range(100, 2000000));

  // every command-line error exits 2, the project's input-error code, with CLI11's message
  // (--help: 0; until session 31 CLI11's own codes, e.g. 105 for a missing file)
  try {
    refuse_empty_arguments<CLI::ValidationError>(argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return command_line_exit_code(app, e);
  }

  try {
    const auto t0 = std::chrono::steady_clock::now();
    if (*run) {
      PipelineOptions o;
      o.manifest = manifest;
      o.out = out;
      o.figures = !no_figures;
      o.pair_analysis_p = pair_p;
      o.verbose = !quiet;
      const PipelineResult r = run_calibration(o);
      const std::string written = (fs::path(out) / "calibration.json").string();
      // the file run wrote, checked as validate checks it (until session 32 only validate warned)
      if (const std::string w = critical_state_warning(r.calibration, written); !w.empty()) std::cerr << "warning: " << w << "\n";
      const auto& ms = r.calibration.microstructural;
      std::cout << "calibration written to " << written << "\n"
                << "  kappa = " << ms.at("kappa").value << " (" << r.calibration.fits["kappa"]["adopted"].get<std::string>()
                << " normalisation; per-bin " << r.calibration.fits["kappa"]["per_bin"]["value"].get<double>()
                << ", total " << r.calibration.fits["kappa"]["total"]["value"].get<double>() << "; paper 0.813)\n"
                << "  n = " << ms.at("n").value << " (paper 0.6), a7 = " << r.calibration.fits["eq7"]["a"]["value"].get<double>()
                << " (paper 0.009755), b_total = " << r.calibration.fits["eq8"]["b_total"]["value"].get<double>()
                << " (paper 0.012)\n";
      for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
      std::cout << "  " << r.written.size() << " files written\n";
    } else if (*figs) {
      // Every figure as CSV and PNG: the CSVs are copied beside the PNGs (data/)
      // and the figures drawn from the copies, so the kept .gp scripts work there.
      std::vector<std::string> warnings;
      const fs::path data = fs::path(fig_out) / "data";
      fs::create_directories(data);
      // copied through the atomic writer: a failed copy never leaves a truncated CSV that the
      // kept .gp scripts would draw
      for (const auto& entry : fs::directory_iterator(fits_dir))
        if (entry.path().extension() == ".csv") {
          std::ifstream in(entry.path(), std::ios::binary);
          if (!in) throw std::runtime_error("cannot read " + entry.path().string());
          std::ostringstream content;
          content << in.rdbuf();
          write_text_atomically(data / entry.path().filename(), content.str());
        }
      const auto w = draw_figures(data, fig_out, &warnings);
      for (const auto& f : w) std::cout << "wrote " << (fs::path(fig_out) / f).string() << "\n";
      for (const auto& m : warnings) std::cerr << "warning: " << m << "\n";
      if (w.empty()) {
        std::cerr << "no figure drawn (no figure CSVs in " << fits_dir << " or gnuplot missing)\n";
        return 1;
      }
    } else if (*val) {
      const Calibration c = load_calibration(vfile);
      // a warning, not an error (the file is valid): no critical state with this phi_cs (run too)
      if (const std::string w = critical_state_warning(c, vfile); !w.empty()) std::cerr << "warning: " << w << "\n";
      std::cout << vfile << ": valid calibration file, schema version " << c.schema_version
                << ", source '" << c.provenance.source << "', " << c.provenance.disks << " disks, "
                << c.provenance.date << "\n";
      for (const auto& [k, p] : c.microstructural) std::cout << "  microstructural." << k << " = " << p.value << " " << p.unit << "\n";
      for (const auto& [k, p] : c.modified_cam_clay) std::cout << "  modified_cam_clay." << k << " = " << p.value << " " << p.unit << "\n";
      if (!copy_to.empty()) {
        save_calibration(c, copy_to);
        std::cout << "copied to " << copy_to << "\n";
      }
    } else if (*fab) {
      // every snapshot read and checked before the output folder is made (a bad one leaves nothing)
      std::vector<ContactSnapshot> snapshots;
      for (const auto& file : fab_files) {
        snapshots.push_back(read_contact_snapshot(file));
        require_fabric_contacts(snapshots.back());
        // the header numbers the summary reads (until session 38 read at its row, after the roses of the
        // snapshots before were written: a '# sigma_1: nan' left them in OUT)
        const ContactSnapshot& s = snapshots.back();
        if (s.meta.count("n_particles")) (void)s.coordination();
        (void)s.number_or("sigma_1", 0);
        (void)s.number_or("sigma_3", 0);
      }
      fs::create_directories(fab_out);
      CsvTable summary({"index", "contacts", "Z", "N0", "a", "a_se", "alpha0_deg", "alpha0_se_deg", "ls_a", "ls_a_ci95",
                        "ls_alpha0_deg", "circle_chi2_dof", "fourier_chi2_dof", "sigma_1", "sigma_3"});
      for (std::size_t i = 0; i < fab_files.size(); ++i) {
        const ContactSnapshot& s = snapshots[i];
        const FourierFabric f = fit_fabric(s.contacts);
        // the rose as the closed outline of the pipeline's fig06 (rose_table, fabric.hpp: polar mode
        // has no 'steps', which gnuplot refused until session 31), the fits at the outline's angles
        const CsvTable outline = rose_table({"N"}, {rose_counts(s.contacts)});
        std::vector<std::string> cols = outline.columns();
        cols.insert(cols.end(), {"fourier", "circle"});
        CsvTable t(cols);
        for (std::size_t r = 0; r < outline.n_rows(); ++r) {
          std::vector<double> row = outline.row(r);
          row.insert(row.end(), {f.evaluate(outline.at(r, "angle_deg")), f.N0});
          t.add_row(row);
        }
        const fs::path csv = fs::path(fab_out) / ("rose_" + std::to_string(i) + ".csv");
        t.write(csv);
        Figure fig;
        // the file name printed as it is (gnuplot_literal: "shear_peak" lost its "_p" to a subscript)
        fig.title = "N(alpha): " + gnuplot_literal(fs::path(fab_files[i]).filename().string());
        fig.width_px = fig.height_px = 800;
        PlotPanel p;
        p.commands = {"set polar", "set angles degrees", "set size square", "unset xtics", "unset ytics",
                      "set border 0", "set grid polar 30", "set rtics"};
        p.series = {S(fs::absolute(csv), "angle_deg", "N", "N(alpha)", "lines"),
                    S(fs::absolute(csv), "angle_deg", "fourier", "N0(1+a cos 2(alpha-alpha0))", "lines"),
                    S(fs::absolute(csv), "angle_deg", "circle", "circle", "lines", "dt 2")};
        fig.panels = {p};
        std::string msg;
        if (!microplast::render_png(fig, fs::path(fab_out) / ("rose_" + std::to_string(i) + ".png"), &msg)) std::cerr << "warning: " << msg << "\n";
        summary.add_row({double(i), double(f.contacts), s.meta.count("n_particles") ? s.coordination() : 0.0, f.N0, f.a, f.a_se,
                         f.alpha0_deg, f.alpha0_se_deg, f.ls_a, f.ls_a_ci, f.ls_alpha0_deg, f.circle_chi2_dof,
                         f.fourier_chi2_dof, s.number_or("sigma_1", 0), s.number_or("sigma_3", 0)});
        std::cout << fab_files[i] << ": " << f.contacts << " contacts, N0 = " << f.N0 << ", a = " << f.a << " +- "
                  << 1.96 * f.a_se << ", alpha0 = " << f.alpha0_deg << " +- " << 1.96 * f.alpha0_se_deg << " deg (95 %)\n";
      }
      summary.write(fs::path(fab_out) / "fabric_summary.csv");
    } else if (*pairs) {
      // Everything is checked and computed before the folder is made (a refused pair leaves nothing).
      const ContactSnapshot A = read_contact_snapshot(pa), B = read_contact_snapshot(pb);
      const PairChange pc = classify_contacts(A, B);
      // the same state twice (e.g. `pairs A A`): until session 31 "fit_proportional: all x are zero"
      // (exit 1, no file named) or, for a sheared A, a slope of 0 with r = 0 (exit 0)
      if (pc.appearing.empty() && pc.disappearing.empty() && pc.steady_alpha_before == pc.steady_alpha_after)
        throw InputError(pb, "(contacts)",
                         "no steady contacts changed between the two snapshots (same state?): " + pa + " and " + pb);
      const double s1 = B.number("sigma_1"), s3 = B.number("sigma_3");
      // Delta alpha is fitted against tau/sigma_N of the later state, which is 0 in every direction
      // when it is hydrostatic
      if (!(s1 != s3))
        throw InputError(pb, "sigma_1",
                         "equals sigma_3 (" + format_g(s3) + " Pa): the later snapshot b is hydrostatic, "
                         "so Delta alpha has no tau/sigma_N to be fitted against (is the order a b reversed?)");
      const AngleChangeRose ar = angle_change_rose(pc, s1, s3);
      const auto ns = rose_counts_of(pc.steady_alpha_before), ng = rose_counts_of(pc.appearing_alpha),
                 nd = rose_counts_of(pc.disappearing_alpha);
      CsvTable t({"angle_deg", "N_steady", "N_appearing", "N_disappearing", "delta_alpha_deg", "tau_over_sigma"});
      for (int b = 0; b < kRoseBins; ++b)
        t.add_row({rose_bin_centre_deg(b), ns[b], ng[b], nd[b], ar.mean_delta_alpha_deg[b], ar.tau_over_sigma[b]});
      t.write(fs::path(pairs_out) / "pairs.csv");
      const double phi = mobilized_friction_deg(s1, s3);
      const auto hg = theta_histogram(pc.appearing_alpha, phi), hd = theta_histogram(pc.disappearing_alpha, phi);
      CsvTable t9({"theta_deg", "N_appearing", "N_disappearing"});
      for (int k = 0; k < kThetaBins; ++k) t9.add_row({-85.0 + 10 * k, hg[k], hd[k]});
      t9.write(fs::path(pairs_out) / "theta.csv");
      std::cout << "steady " << pc.steady.size() << ", appearing " << pc.appearing.size() << ", disappearing "
                << pc.disappearing.size() << "; Delta alpha = " << ar.slope_deg << " +- " << ar.slope_se_deg
                << " deg * tau/sigma_N (r = " << ar.correlation << ")\n";
    } else if (*imp) {
      const LammpsImport r = import_lammps(local, particles, io);
      write_contact_snapshot(r.contacts, imp_out + ".contacts.csv");
      write_particles(r.particles, {{"source", r.contacts.meta.at("source")}}, imp_out + ".particles.csv");
      std::cout << "wrote " << imp_out << ".contacts.csv (" << r.contacts.contacts.size() << " contacts, Z = "
                << r.contacts.coordination() << ", force on the " << r.force_on << " particle) and "
                << imp_out << ".particles.csv (" << r.particles.size() << " particles)\n";
    } else if (*syn) {
      fs::create_directories(syn_out);
      write_synthetic_campaign(spec, syn_out, seed);
      std::cout << "wrote a synthetic campaign (known parameters, NOT DEM) to " << syn_out << "/manifest.json\n";
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "done in " << s << " s\n";
  } catch (const InputError& e) {
    std::cerr << "input error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
