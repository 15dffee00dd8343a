#include "eigentrack/host/cli.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace eigentrack::host {

std::pair<std::string, double> nameNumber(const std::string &context, const std::string &text)
{
    const std::size_t eq = text.find('=');
    const std::string name = text.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : text.substr(eq + 1);
    char *end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    if (name.empty() || value.empty() || *end != '\0')
        throw std::runtime_error(context + ": '" + text + "' is not NAME=NUMBER");
    return {name, number};
}

std::vector<std::string> splitList(const std::string &list)
{
    std::vector<std::string> items;
    std::stringstream in(list);
    std::string item;
    while (std::getline(in, item, ','))
        if (!item.empty()) items.push_back(item);
    return items;
}

std::vector<double> numberList(const std::string &option, const std::string &list)
{
    std::vector<double> values;
    for (const auto &item : splitList(list)) {
        char *end = nullptr;
        const double value = std::strtod(item.c_str(), &end);
        if (*end != '\0' || !(value >= 0)) throw std::runtime_error("--" + option + " expects numbers, got '" + list + "'");
        values.push_back(value);
    }
    return values;
}

CommandLine::CommandLine(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary))
{
}

CommandLine &CommandLine::option(const std::string &name, const std::string &help, const std::string &defaultValue)
{
    order_.push_back(name);
    specs_[name] = Spec{help, defaultValue, false};
    return *this;
}

CommandLine &CommandLine::flag(const std::string &name, const std::string &help)
{
    order_.push_back(name);
    specs_[name] = Spec{help, "", true};
    return *this;
}

bool CommandLine::parse(int argc, char **argv, int first)
{
    for (int i = first; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            std::fputs(usage().c_str(), stdout);
            helpShown_ = true;
            return false;
        }
        if (arg.rfind("--", 0) != 0) {
            fail(command_, "unexpected argument '" + arg + "' (see --help)");
            return false;
        }
        std::string name = arg.substr(2), value;
        bool inlineValue = false;
        if (auto eq = name.find('='); eq != std::string::npos) {
            value = name.substr(eq + 1);
            name = name.substr(0, eq);
            inlineValue = true;
        }
        auto it = specs_.find(name);
        if (it == specs_.end()) {
            fail(command_, "unknown option --" + name + " (see --help)");
            return false;
        }
        if (it->second.isFlag) {
            if (inlineValue) {
                fail(command_, "option --" + name + " takes no value");
                return false;
            }
            values_.emplace(name, "1");
            continue;
        }
        if (!inlineValue) {
            if (i + 1 >= argc) {
                fail(command_, "option --" + name + " needs a value");
                return false;
            }
            value = argv[++i];
        }
        values_.emplace(name, value);
    }
    return true;
}

bool CommandLine::has(const std::string &name) const
{
    if (values_.count(name)) return true;
    auto it = specs_.find(name);
    return it != specs_.end() && !it->second.defaultValue.empty();
}

std::string CommandLine::get(const std::string &name) const
{
    auto range = values_.equal_range(name);
    if (range.first != range.second) return std::prev(range.second)->second;
    auto it = specs_.find(name);
    return it == specs_.end() ? std::string() : it->second.defaultValue;
}

std::vector<std::string> CommandLine::getAll(const std::string &name) const
{
    std::vector<std::string> out;
    auto range = values_.equal_range(name);
    for (auto it = range.first; it != range.second; ++it) out.push_back(it->second);
    return out;
}

double CommandLine::getDouble(const std::string &name) const
{
    std::string v = get(name);
    char *end = nullptr;
    double d = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0') {
        fail(command_, "option --" + name + " expects a number, got '" + v + "'");
        std::exit(2);
    }
    return d;
}

int CommandLine::getInt(const std::string &name) const
{
    std::string v = get(name);
    char *end = nullptr;
    long d = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0') {
        fail(command_, "option --" + name + " expects an integer, got '" + v + "'");
        std::exit(2);
    }
    return static_cast<int>(d);
}

bool CommandLine::flagSet(const std::string &name) const { return values_.count(name) > 0; }

std::string CommandLine::usage() const
{
    std::ostringstream out;
    out << "usage: eigentrack " << command_ << " [options]\n\n" << summary_ << "\n\noptions:\n";
    for (const auto &name : order_) {
        const Spec &s = specs_.at(name);
        std::string left = "  --" + name + (s.isFlag ? "" : " VALUE");
        out << left;
        if (left.size() < 28) out << std::string(28 - left.size(), ' ');
        else out << "\n" << std::string(28, ' ');
        out << s.help;
        if (!s.defaultValue.empty()) out << " (default: " << s.defaultValue << ")";
        out << "\n";
    }
    out << "  --help                    show this text\n";
    return out.str();
}

int fail(const std::string &command, const std::string &message)
{
    std::fprintf(stderr, "eigentrack %s: %s\n", command.c_str(), message.c_str());
    return 1;
}

}  // namespace eigentrack::host
