#include "cli/command_line.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace patchwork::cli {

namespace {

constexpr size_t kHelpWidth = 100;     // columns of --help text
constexpr size_t kOptionColumn = 24;   // where an option's help starts
const char* const kWorldGroup = "world options (every command)";

// `units` filled into lines of at most kHelpWidth columns, one space apart: the first line
// continues at column `column`, the others start at column `indent`.
std::string fill_units(const std::vector<std::string>& units, size_t column, size_t indent) {
    std::string out;
    size_t used = column;
    bool line_empty = true;
    for (const std::string& unit : units) {
        if (!line_empty && used + 1 + unit.size() > kHelpWidth) {
            out += "\n" + std::string(indent, ' ');
            used = indent;
            line_empty = true;
        }
        if (!line_empty) out += ' ', ++used;
        out += unit;
        used += unit.size();
        line_empty = false;
    }
    return out;
}

// `text` split at spaces, except inside [...] (a usage line's optional parts stay whole).
std::vector<std::string> split_words(const std::string& text) {
    std::vector<std::string> words(1);
    int depth = 0;
    for (char c : text) {
        depth += c == '[' ? 1 : c == ']' ? -1 : 0;
        if (c == ' ' && depth == 0) {
            if (!words.back().empty()) words.emplace_back();
        } else {
            words.back() += c;
        }
    }
    if (words.back().empty()) words.pop_back();
    return words;
}

std::string fill(const std::string& text, size_t column, size_t indent) { return fill_units(split_words(text), column, indent); }

// "a, b or c".
std::string either(const std::vector<std::string>& names) {
    std::string out;
    for (size_t k = 0; k < names.size(); ++k) out += (k == 0 ? "" : k + 1 == names.size() ? " or " : ", ") + names[k];
    return out;
}

bool is_flag(const CLI::Option* o) { return o->get_items_expected_max() == 0; }
bool is_help(const CLI::Option* o) { return o->check_lname("help"); }

// "--x TX", "--json", "FILE".
std::string option_words(const CLI::Option* o) {
    if (o->get_positional() && o->get_lnames().empty()) return o->get_name(true);
    const std::string name = o->get_name(false, true);
    return is_flag(o) ? name : name + " " + o->get_type_name();
}

} // namespace

std::string format_number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// ---- OptionRef ---------------------------------------------------------------------------------

OptionRef& OptionRef::required() {
    option_->required();
    return *this;
}

OptionRef& OptionRef::default_text(const std::string& text) {
    option_->default_str(text);
    return *this;
}

// ---- Declarations ------------------------------------------------------------------------------

CommandLine::CommandLine(std::string program, std::string command, std::string description)
    : owned_(std::make_unique<CLI::App>("", command.empty() ? program : command)),
      app_(owned_.get()),
      parent_(nullptr),
      program_(std::move(program)),
      name_(std::move(command)),
      description_(std::move(description)) {
    app_->set_help_flag("-h,--help", "print this help and exit");
}

CommandLine::CommandLine(CommandLine* parent, CLI::App* app, std::string name, std::string description)
    : app_(app), parent_(parent), program_(parent->program_), name_(std::move(name)), description_(std::move(description)) {
    app_->set_help_flag("-h,--help", "print this help and exit");
}

CommandLine::~CommandLine() = default;

OptionRef CommandLine::add(const std::string& name, std::function<void(const std::string&)> store, const std::string& value_name,
                           const std::string& help, const std::string& default_text) {
    // Values are taken as text and parsed by `store` alone (CLI11's own conversion would accept
    // "" as 0 and read numbers through long double); a second occurrence is refused.
    CLI::Option* o = app_->add_option_function<std::string>("--" + name, std::move(store), help);
    o->type_name(value_name);
    o->default_str(default_text);
    o->multi_option_policy(CLI::MultiOptionPolicy::Throw);
    return OptionRef(o);
}

OptionRef CommandLine::number(const std::string& name, double& target, double lo, double hi, const std::string& value_name,
                              const std::string& help) {
    return add(name, [&target, name, lo, hi](const std::string& text) { target = parse_number(name, text, lo, hi); }, value_name, help,
               format_number(target));
}

OptionRef CommandLine::text(const std::string& name, std::string& target, const std::string& value_name, const std::string& help) {
    return add(name, [&target](const std::string& text) { target = text; }, value_name, help, target);
}

OptionRef CommandLine::choice(const std::string& name, std::string& target, const std::vector<std::string>& choices, const std::string& help) {
    std::string list;
    for (size_t k = 0; k < choices.size(); ++k) list += (k ? "|" : "") + choices[k];
    const std::string names = either(choices);
    return add(name,
               [&target, name, choices, names](const std::string& text) {
                   if (std::find(choices.begin(), choices.end(), text) == choices.end())
                       throw UsageError("--" + name + " " + text + ": expected " + names);
                   target = text;
               },
               list, help, target);
}

OptionRef CommandLine::flag(const std::string& name, bool& target, const std::string& help) {
    CLI::Option* o = app_->add_flag("--" + name, target, help);
    o->disable_flag_override();  // --json=yes is refused ("takes no value")
    o->multi_option_policy(CLI::MultiOptionPolicy::Throw);
    return OptionRef(o);
}

OptionRef CommandLine::positional(const std::string& value_name, std::string& target, const std::string& help) {
    CLI::Option* o = app_->add_option(value_name, target, help);
    o->required();
    return OptionRef(o);
}

OptionRef CommandLine::positionals(const std::string& value_name, std::vector<std::string>& targets, int min_count, const std::string& help) {
    CLI::Option* o = app_->add_option(value_name, targets, help);
    o->expected(min_count, CLI::detail::expected_max_vector_size);
    if (min_count > 0) o->required();
    return OptionRef(o);
}

void CommandLine::add_world_options() {
    world_options_ = true;
    text("world", world_file_, "FILE",
         "world parameters (TOML); default: the built-in default world (data-files/worlds/default.toml holds the same values)")
        .default_text("");
    integer("seed", seed_, 0, INT64_MAX, "N", "world seed, 0 .. 2^63-1 (shorthand for --set seed=N)").default_text("");
    CLI::Option* set = app_->add_option("--set", overrides_, "override one parameter, dotted keys as in the TOML (repeatable)");
    set->type_name("KEY=VALUE");
    set->allow_extra_args(false);  // one value per --set: `--set a=1 stray` leaves `stray` unexpected
    for (const std::string n : {"--world", "--seed", "--set"}) app_->get_option(n)->group(kWorldGroup);
}

CommandLine& CommandLine::subcommand(const std::string& name, const std::string& description) {
    CLI::App* sub = app_->add_subcommand(name, description);
    subcommands_.push_back(std::unique_ptr<CommandLine>(new CommandLine(this, sub, name, description)));
    app_->require_subcommand(1);
    return *subcommands_.back();
}

const CommandLine* CommandLine::chosen_subcommand() const {
    for (const auto& s : subcommands_)
        if (s->app_->parsed()) return s.get();
    return nullptr;
}

std::vector<std::string> CommandLine::subcommand_names() const {
    std::vector<std::string> names;
    for (const auto& s : subcommands_) names.push_back(s->name_);
    return names;
}

void CommandLine::set_usage(std::vector<std::string> forms) { usage_forms_ = std::move(forms); }

// ---- Parsing -----------------------------------------------------------------------------------

int64_t CommandLine::parse_integer(const std::string& name, const std::string& text, int64_t lo, int64_t hi) {
    int64_t out = 0;
    const auto res = std::from_chars(text.data(), text.data() + text.size(), out);
    if (res.ec != std::errc() || res.ptr != text.data() + text.size() || text.empty())
        throw UsageError("--" + name + " " + text + ": expected an integer");
    check_integer(name, out, lo, hi);
    return out;
}

void CommandLine::check_integer(const std::string& name, int64_t value, int64_t lo, int64_t hi) {
    if (value < lo || value > hi)
        throw UsageError("--" + name + " " + std::to_string(value) + ": out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

double CommandLine::parse_number(const std::string& name, const std::string& text, double lo, double hi) {
    double out = 0.0;
    const auto res = std::from_chars(text.data(), text.data() + text.size(), out);
    if (res.ec != std::errc() || res.ptr != text.data() + text.size() || text.empty() || !std::isfinite(out))
        throw UsageError("--" + name + " " + text + ": expected a number");
    out += 0.0;  // −0 is 0 for every option: code downstream may key on a value's bits
    if (!(out > lo && out <= hi))
        throw UsageError("--" + name + " " + text + ": out of range (" + format_number(lo) + ", " + format_number(hi) + "]");
    return out;
}

bool CommandLine::help_given() const {
    if (app_->get_help_ptr()->count() > 0) return true;
    return std::any_of(subcommands_.begin(), subcommands_.end(), [](const auto& s) { return s->help_given(); });
}

bool CommandLine::parse(const std::vector<std::string>& args) {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
    try {
        app_->parse(reversed);
        return true;
    } catch (const CLI::CallForHelp&) {
    } catch (const std::exception& e) {
        // Values are checked while the words are read; a --help among them still wins.
        if (!help_given()) throw translate(e);
    }
    const CommandLine* sub = chosen_subcommand();
    std::fputs((sub && sub->help_given() ? sub : this)->help().c_str(), stdout);
    return false;
}

// CLI11's errors in this project's words, naming the option and the command. Its exceptions
// carry only a message, so the option is found from the parsed state (which option has too
// many values), or from the name CLI11 puts first in its message.
UsageError CommandLine::translate(const std::exception& e) const {
    const CommandLine* sub = chosen_subcommand();
    if (sub) return sub->translate(e);
    const std::string command = "'" + full_name() + "'";
    // A word the command does not know is reported first, whatever CLI11 stopped at: a
    // misspelt option is the cause of the missing one, not the other way round.
    if (const std::vector<std::string> extra = app_->remaining(); !extra.empty()) {
        const std::string& a = extra.front();
        if (a.size() > 1 && a[0] == '-' && a != "--")
            return UsageError("unknown option '" + a.substr(0, a.find('=')) + "' for " + command, usage());
        if (!subcommands_.empty()) return UsageError("unknown subcommand '" + a + "': expected " + either(subcommand_names()), usage());
        return UsageError("unexpected argument '" + a + "'", usage());
    }
    if (const auto* u = dynamic_cast<const UsageError*>(&e)) return UsageError(u->what(), usage());
    const std::string what = e.what();
    if (dynamic_cast<const CLI::RequiredError*>(&e)) {
        if (!subcommands_.empty()) return UsageError("expected a subcommand: " + either(subcommand_names()), usage());
        std::string missing;
        for (const CLI::Option* o : app_->get_options())
            if (o->get_required() && o->count() == 0)
                missing += (missing.empty() ? "" : " and ") + (o->get_lnames().empty() ? o->get_name(true) : o->get_name(false, true));
        if (!missing.empty()) return UsageError(command + " needs " + missing, usage());
    }
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
        for (const CLI::Option* o : app_->get_options()) {
            if (o->get_positional() && o->get_lnames().empty()) {
                if (what.rfind(o->get_name(true) + ":", 0) == 0) return UsageError(what, usage());
                continue;
            }
            const std::string name = o->get_name(false, true);
            if (o->get_multi_option_policy() == CLI::MultiOptionPolicy::Throw && o->count() > 1)
                return UsageError("option '" + name + "' given twice", usage());
            if (what.rfind(name + ":", 0) == 0) return UsageError("option '" + name + "' needs a value", usage());
            if (what.rfind(name.substr(2) + " was given a disallowed flag override", 0) == 0)
                return UsageError("option '" + name + "' takes no value", usage());
        }
    }
    return UsageError(what, usage());
}

bool CommandLine::given(const std::string& name) const {
    const CLI::Option* o = app_->get_option_no_throw("--" + name);
    return o && o->count() > 0;
}

WorldParams CommandLine::world() const {
    WorldParams p = given("world") ? load_world_file(world_file_) : WorldParams{};
    if (given("seed")) p.seed = seed_;
    for (const std::string& s : overrides_) apply_override(p, s);
    p.validate();
    return p;
}

// ---- Help --------------------------------------------------------------------------------------

std::string CommandLine::full_name() const {
    if (parent_) return parent_->full_name() + " " + name_;
    return name_.empty() ? program_ : name_;
}

std::string CommandLine::usage() const {
    const std::string head = name_.empty() && !parent_ ? program_ : program_ + " " + full_name();
    std::vector<std::string> forms = usage_forms_;
    if (forms.empty()) {
        std::string words;
        if (!subcommands_.empty()) {
            for (const std::string& n : subcommand_names()) words += (words.empty() ? "" : "|") + n;
            words += " ...";
        }
        for (const CLI::Option* o : app_->get_options()) {
            if (is_help(o) || o->get_group() == kWorldGroup) continue;
            std::string w = option_words(o);
            if (o->get_positional() && o->get_lnames().empty() && o->get_items_expected_max() > 1) w += "...";
            words += (words.empty() ? "" : " ") + (o->get_required() ? w : "[" + w + "]");
        }
        if (world_options_) words += (words.empty() ? "" : " ") + std::string("[world options]");
        forms.push_back(words);
    }
    std::string out;
    for (size_t k = 0; k < forms.size(); ++k) {
        const std::string lead = (k == 0 ? "usage: " : "       ") + head + " ";
        out += lead + fill(forms[k], lead.size(), lead.size()) + "\n";
    }
    return out;
}

std::string CommandLine::help() const {
    std::string out = usage();
    if (parent_) {  // a subcommand's description is one paragraph, also listed in its parent's help
        out += "\n" + fill(description_, 0, 0) + "\n";
    } else if (!description_.empty()) {  // a command's is written wrapped, as it appears
        out += "\n" + description_ + (description_.back() == '\n' ? "" : "\n");
    }
    if (!subcommands_.empty()) {
        out += "\nsubcommands ('" + program_ + " " + full_name() + " SUBCOMMAND --help' for each):\n";
        for (const auto& s : subcommands_) {
            std::string line = "  " + s->name_;
            line += std::string(line.size() < kOptionColumn ? kOptionColumn - line.size() : 1, ' ');
            out += line + fill(s->description_, kOptionColumn, kOptionColumn) + "\n";
        }
    }
    // Options by group, in the order the groups first appear; --help last.
    std::vector<std::string> groups;
    for (const CLI::Option* o : app_->get_options())
        if (!is_help(o) && std::find(groups.begin(), groups.end(), o->get_group()) == groups.end()) groups.push_back(o->get_group());
    for (const std::string& group : groups) {
        out += "\n" + std::string(group == "Options" ? "options" : group) + ":\n";
        for (const CLI::Option* o : app_->get_options()) {
            if (is_help(o) || o->get_group() != group) continue;
            std::string line = "  " + option_words(o);
            line += line.size() + 2 <= kOptionColumn ? std::string(kOptionColumn - line.size(), ' ') : "\n" + std::string(kOptionColumn, ' ');
            std::string text = o->get_description();
            if (o->get_required()) text += " (required)";
            else if (!is_flag(o) && !o->get_default_str().empty()) text += " (default " + o->get_default_str() + ")";
            out += line + fill(text, kOptionColumn, kOptionColumn) + "\n";
        }
    }
    out += "  -h, --help" + std::string(kOptionColumn - 12, ' ') + "print this help and exit\n";
    return out;
}

} // namespace patchwork::cli
