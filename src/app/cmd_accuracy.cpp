// crackle accuracy [--preset ci|full] [-j JOBS] -o DIR: the accuracy-versus-cost study of
// issue 6 (docs/accuracy.md). Each run is a child process `/proc/self/exe run DIR/base.toml
// --set ...` writing DIR/<setting>/seed=<k>; several run at once; a complete folder (holding
// summary.json) is skipped, so an interrupted study resumes. The study is src/accuracy: the
// statistics in study.cpp, the runs still to do and the report (DIR/accuracy.csv, .json, .md) in
// report.cpp, the launch of the runs and the figure (src/figures/accuracy.py: DIR/accuracy.png and
// .pdf) in launch.cpp (accuracy::run_study); this file parses the options and prints the outcome.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "accuracy/launch.hpp"
#include "app/commands.hpp"
#include "ensemble/executor.hpp"

namespace crackle::app {
namespace {
namespace fs = std::filesystem;
namespace acc = crackle::accuracy;

/// Prints what the study found (families, effects that can be left out, incomplete runs).
void print_report(const acc::StudyOptions& opt, const acc::StudyOutcome& o) {
  const acc::Invocation& call = o.study.call;
  const acc::StudyResult& result = o.result;
  const fs::path root(opt.out);
  if (!opt.quiet) {
    std::printf("crackle accuracy: %zu runs (%zu run now, %zu skipped) in %s; outputs in %s/ (accuracy.csv, "
                "accuracy.json, accuracy.md%s)\n",
                o.study.n_total, call.runs_started, call.runs_skipped, ensemble::format_duration(call.runs_wall_s).c_str(),
                root.c_str(), opt.no_figure ? "" : ", accuracy.png, accuracy.pdf");
    for (const auto& f : result.families) {
      if (f.knob == "effects") continue;
      std::printf("  %s: %s\n", f.knob.c_str(),
                  f.recommended ? fmt::format("{} ({:.1f} s/run; reference {}: {:.1f} s/run)",
                                              f.members[*f.recommended].value, f.members[*f.recommended].wall_s,
                                              f.members[f.reference].value, f.members[f.reference].wall_s)
                                      .c_str()
                                : "no setting below the scatter");
    }
    std::string drop;
    for (const auto& e : result.droppable_effects) drop += " " + e;
    std::printf("  effects that can be left out:%s\n", drop.empty() ? " none" : drop.c_str());
  }
  if (!result.failed_runs.empty()) {
    std::string list;
    for (const auto& f : result.failed_runs) list += "\n  " + (root / f).string();
    std::fprintf(stderr, "crackle accuracy: error: %zu run(s) incomplete (their observables are missing):%s\n",
                 result.failed_runs.size(), list.c_str());
  }
}

int cmd_accuracy(const acc::StudyOptions& opt) {
  const acc::StudyOutcome o = acc::run_study(opt);
  switch (o.status) {
    case acc::StudyOutcome::Status::other_rank:
      break;
    case acc::StudyOutcome::Status::dry_run:
      for (const auto& j : o.study.todo) {
        std::string ov;
        for (const auto& x : o.study.plan.settings[j.setting].overrides) ov += " " + x;
        std::printf("run %s (cost %.2g)%s\n", j.rel.c_str(), j.cost, ov.c_str());
      }
      break;
    case acc::StudyOutcome::Status::interrupted:
      std::fprintf(stderr, "crackle accuracy: interrupted; run the same command again to resume.\n");
      break;
    case acc::StudyOutcome::Status::done:
      if (o.figure_failed)
        std::fprintf(stderr, "crackle accuracy: the figure script failed (exit %d):\n%s\n", o.figure_exit,
                     o.figure_log.c_str());
      print_report(opt, o);
      break;
  }
  return o.exit_code;
}

const RegisterCommand reg_accuracy{
    {"accuracy", "accuracy against cost: Δt, integrator, v0, resolution and each effect vs a reference (issue 6)", 70,
     [](CLI::App& sub) {
       auto opt = std::make_shared<acc::StudyOptions>();
       sub.add_option("-o,--out", opt->out, "study folder: DIR/<setting>/seed=<k>, accuracy.{csv,json,md,png,pdf}")
           ->required();
       sub.add_option("--preset", opt->preset, "ci (reduced, ≈ 5 min on 2 cores) or full")
           ->check(CLI::IsMember({"ci", "full"}))
           ->capture_default_str();
       sub.add_option("-j,--jobs", opt->jobs, "runs at once (0 = number of cores)")->capture_default_str();
       sub.add_option("--seeds", opt->seeds, "seeds (specimen.seed = breaking.seed = k; default: the preset's)");
       sub.add_option("--scene", opt->scene, "base scene (default: the built-in 30 × 12 l_p bar of docs/accuracy.md)");
       sub.add_option("--set", opt->set, "override keys of the base scene: --set section.key=value ...")->take_all();
       sub.add_option("--energy-tolerance", opt->energy_tolerance,
                      "accepted |energy residual| / plate work of a setting (the residual's own criterion)")
           ->check(CLI::PositiveNumber)
           ->capture_default_str();
       sub.add_option("--python", opt->python, "Python with matplotlib (default $CRACKLE_PYTHON or /usr/bin/python3)");
       sub.add_flag("--no-figure", opt->no_figure, "do not draw accuracy.png/.pdf");
       sub.add_flag("-n,--dry-run", opt->dry_run, "print the runs still to do; start nothing");
       sub.add_flag("-q,--quiet", opt->quiet, "no progress lines");
       return std::function<int()>([opt] { return cmd_accuracy(*opt); });
     }}};

}  // namespace
}  // namespace crackle::app
