// The command-line tool's subcommands. Each command lives in its own file
// and registers itself with MANNEQUIN_REGISTER_COMMAND, so adding one never
// touches another's file. Commands are thin: parse options, call the
// library, format the result. A library InputError becomes "error: ..."
// on stderr and exit code 1.
#pragma once

#include <memory>

#include <CLI/CLI.hpp>

namespace mannequin::cli {

class Command {
 public:
  virtual ~Command() = default;
  // Declares the subcommand and its options on the parent app.
  virtual CLI::App* add(CLI::App& parent) = 0;
  // Runs after parsing when this subcommand was chosen; returns the exit code.
  virtual int run() = 0;
};

using CommandFactory = std::unique_ptr<Command> (*)();
bool registerCommand(int order, CommandFactory factory);

}  // namespace mannequin::cli

// Registers Type (a Command); use it right after the class, in the same
// namespace. order: position in --help (smaller first).
#define MANNEQUIN_REGISTER_COMMAND(Type, order)                                         \
  [[maybe_unused]] const bool registered_##Type = ::mannequin::cli::registerCommand( \
      order, []() -> std::unique_ptr<::mannequin::cli::Command> { return std::make_unique<Type>(); });
