#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace opspace::studies::cli {
/// Registers `opspace inspect`; returns the action that runs it after parsing.
std::function<int()> addInspectCommand(CLI::App& app);
/// Registers `opspace summary` (the main job for now).
std::function<int()> addSummaryCommand(CLI::App& app);
/// Registers `opspace invariance`.
std::function<int()> addInvarianceCommand(CLI::App& app);
/// Registers `opspace simulate`.
std::function<int()> addSimulateCommand(CLI::App& app);
/// Registers `opspace theorem1`.
std::function<int()> addTheorem1Command(CLI::App& app);
/// Registers `opspace theorem2`.
std::function<int()> addTheorem2Command(CLI::App& app);
/// Registers `opspace theorem3`.
std::function<int()> addTheorem3Command(CLI::App& app);
/// Registers `opspace singularities`.
std::function<int()> addSingularitiesCommand(CLI::App& app);
/// Registers `opspace robots`.
std::function<int()> addRobotsCommand(CLI::App& app);
/// `opspace study list | run | merge` (study_command.cpp).
std::function<int()> addStudyCommand(CLI::App& app);
/// `opspace view` (view_command.cpp): a 3-D view in one HTML file.
std::function<int()> addViewCommand(CLI::App& app);
/// `opspace paper` (paper_command.cpp): the main job.
std::function<int()> addPaperCommand(CLI::App& app);
}  // namespace opspace::studies::cli
