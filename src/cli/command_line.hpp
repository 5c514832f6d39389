// One command's command line: every option declared once, with its value's name, its help, its
// range and its default, parsed by CLI11 (Debian libcli11-dev), which also writes the --help text
// and the usage line from those declarations.
//
// CLI11 is a large header library, so it stays in command_line.cpp: commands see this plain
// interface. Values are parsed by our own functions (option_values.hpp), which throw UsageError
// with a message naming the option and the value, e.g. "--x abc: expected an integer"; CLI11's
// own errors (unknown options, a missing value, an option given twice, a missing required one)
// are put in the same words. A bad command line exits 2 (main.cpp).
//
//     CommandLine cl("patchwork", "tile", "Builds one tile and prints its figures.");
//     int64_t x = 0;
//     cl.integer("x", x, -limit, limit, "TX", "tile column, in level-L tiles").required();
//     cl.add_world_options();
//     if (!cl.parse(args)) return 0;  // --help was printed
#pragma once

#include "patchwork/error.hpp"
#include "patchwork/world_params.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
} // namespace CLI

namespace patchwork::cli {

/// A bad command line: main prints the message, the command's usage line and a hint, exits 2.
class UsageError : public Error {
public:
    explicit UsageError(const std::string& message, std::string usage = {}) : Error(message), usage_(std::move(usage)) {}
    /// The usage line(s) of the command that refused it ("usage: patchwork tile ..."), or empty.
    const std::string& usage() const { return usage_; }

private:
    std::string usage_;
};

/// `v` as printf's %g writes it, for messages and help ("1e+07", "0.5").
std::string format_number(double v);

/// A declared option, to mark it required, repeatable, or to say its default in words.
class OptionRef {
public:
    explicit OptionRef(CLI::Option* option) : option_(option) {}
    /// The command refuses to run without it ("'tile' needs --x").
    OptionRef& required();
    /// Replaces the default shown in --help (by default the target's value at declaration; empty:
    /// none shown, for options whose absence means something, like "one thread per core").
    OptionRef& default_text(const std::string& text);

private:
    CLI::Option* option_;
};

class CommandLine {
public:
    /// `program` is the executable users type ("patchwork", "patchwork-viewer"), `command` the
    /// command after it ("tile"; empty for a program without commands). `description` is the
    /// prose of --help between the usage line and the options, wrapped by the caller.
    CommandLine(std::string program, std::string command, std::string description);
    ~CommandLine();
    CommandLine(const CommandLine&) = delete;
    CommandLine& operator=(const CommandLine&) = delete;

    // ---- Declarations: `name` without the dashes; `target` is written when the option is given
    // ---- (it keeps its value otherwise, which --help shows as the default).

    /// An integer in [lo, hi], written in decimal without a sign for zero or positives.
    template <class Int>
    OptionRef integer(const std::string& name, Int& target, int64_t lo, int64_t hi, const std::string& value_name, const std::string& help) {
        return add(name, [&target, name, lo, hi](const std::string& text) { target = static_cast<Int>(parse_integer(name, text, lo, hi)); },
                   value_name, help, std::to_string(target));
    }
    /// A finite number in (lo, hi] (so "positive" is lo = 0).
    OptionRef number(const std::string& name, double& target, double lo, double hi, const std::string& value_name, const std::string& help);
    /// Any text (a path, an address).
    OptionRef text(const std::string& name, std::string& target, const std::string& value_name, const std::string& help);
    /// One of `choices`; --help lists them as the value's name ("obj|gltf|3dtiles").
    OptionRef choice(const std::string& name, std::string& target, const std::vector<std::string>& choices, const std::string& help);
    /// A value of any type parsed by `parse` (which throws UsageError naming --`name`).
    template <class T, class Parse>
    OptionRef value(const std::string& name, T& target, Parse parse, const std::string& value_name, const std::string& help,
                    const std::string& default_text = {}) {
        return add(name, [&target, parse](const std::string& text) { target = parse(text); }, value_name, help, default_text);
    }
    /// A switch without a value: `target` becomes true when given.
    OptionRef flag(const std::string& name, bool& target, const std::string& help);
    /// A required positional argument ("FILE").
    OptionRef positional(const std::string& value_name, std::string& target, const std::string& help);
    /// Positional arguments ("IN..."), `min_count` of them at least; after any single ones.
    OptionRef positionals(const std::string& value_name, std::vector<std::string>& targets, int min_count, const std::string& help);

    /// --world FILE, --seed N and --set KEY=VALUE (repeatable): read by world().
    void add_world_options();

    /// A subcommand ("cache info"), owned by this command line, declared like it.
    CommandLine& subcommand(const std::string& name, const std::string& description);
    /// The subcommand the command line chose, or nullptr.
    const CommandLine* chosen_subcommand() const;
    const std::string& name() const { return name_; }

    /// Usage lines in place of the generated one, for a command with several forms (each
    /// without the "usage: " prefix).
    void set_usage(std::vector<std::string> forms);

    /// Parses `args` (the words after the command's name). Returns false when --help (or -h)
    /// was given as an option, anywhere; the help was then printed to stdout. A "--help" that is
    /// another option's value (--set --help) is that value. Throws UsageError otherwise.
    bool parse(const std::vector<std::string>& args);

    /// Whether --`name` was given.
    bool given(const std::string& name) const;

    /// --world FILE (or the built-in default world), then --seed, then each --set in order,
    /// then WorldParams::validate(); throws Error (exit 1) for a bad file or value.
    WorldParams world() const;

    /// The --help text and the usage line(s), generated from the declarations.
    std::string help() const;
    std::string usage() const;

    /// Parses a decimal integer for --`name` in [lo, hi]; throws UsageError naming the option and
    /// the value ("--x abc: expected an integer", "--x 99: out of range [0, 12]").
    static int64_t parse_integer(const std::string& name, const std::string& text, int64_t lo, int64_t hi);
    /// Throws the UsageError parse_integer throws for `value` outside [lo, hi] (a range that
    /// depends on another option, checked after parse()).
    static void check_integer(const std::string& name, int64_t value, int64_t lo, int64_t hi);
    /// Parses a finite number for --`name` in (lo, hi]; throws UsageError likewise.
    static double parse_number(const std::string& name, const std::string& text, double lo, double hi);

private:
    CommandLine(CommandLine* parent, CLI::App* app, std::string name, std::string description);
    OptionRef add(const std::string& name, std::function<void(const std::string&)> store, const std::string& value_name,
                  const std::string& help, const std::string& default_text);
    std::string full_name() const;
    std::vector<std::string> subcommand_names() const;
    UsageError translate(const std::exception& e) const;
    bool help_given() const;

    std::unique_ptr<CLI::App> owned_;  // the root's app; a subcommand's belongs to its parent's
    CLI::App* app_;
    CommandLine* parent_;
    std::string program_, name_, description_;
    std::vector<std::string> usage_forms_;
    std::vector<std::unique_ptr<CommandLine>> subcommands_;
    bool world_options_ = false;
    std::string world_file_;
    int64_t seed_ = 0;
    std::vector<std::string> overrides_;
};

} // namespace patchwork::cli
