#pragma once
// A small command-line parser shared by the subcommands of `eigentrack`:
// --name value / --name=value options, flags, --help, and one-line errors.

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace eigentrack::host {

// "NAME=NUMBER" (as --set, --completion-set and --variant items take it) as
// its name and value; throws std::runtime_error "<context>: '<text>' is not
// NAME=NUMBER" otherwise.
std::pair<std::string, double> nameNumber(const std::string &context, const std::string &text);

// The non-empty items of a comma-separated list.
std::vector<std::string> splitList(const std::string &list);
// A comma-separated list of numbers ≥ 0 (as --gaps and --one-step-offset
// take them); throws std::runtime_error "--<option> expects numbers, got
// '<list>'" otherwise.
std::vector<double> numberList(const std::string &option, const std::string &list);

class CommandLine {
public:
    CommandLine(std::string command, std::string summary);

    // An option that takes a value; defaultValue "" means "not given".
    CommandLine &option(const std::string &name, const std::string &help, const std::string &defaultValue = "");
    CommandLine &flag(const std::string &name, const std::string &help);

    // Parses argv[first..argc). Returns false and prints a one-line error on
    // stderr (or the help text on stdout, setting helpShown()) on failure.
    bool parse(int argc, char **argv, int first = 1);
    bool helpShown() const { return helpShown_; }

    bool has(const std::string &name) const;  // given on the command line or defaulted
    std::string get(const std::string &name) const;
    double getDouble(const std::string &name) const;  // exits with a message when malformed
    int getInt(const std::string &name) const;
    bool flagSet(const std::string &name) const;
    // All values of a repeatable option, in the order given.
    std::vector<std::string> getAll(const std::string &name) const;

    std::string usage() const;

private:
    struct Spec {
        std::string help;
        std::string defaultValue;
        bool isFlag = false;
    };
    std::string command_;
    std::string summary_;
    std::vector<std::string> order_;
    std::map<std::string, Spec> specs_;
    std::multimap<std::string, std::string> values_;
    bool helpShown_ = false;
};

// Prints "eigentrack <command>: <message>" on stderr and returns 1.
int fail(const std::string &command, const std::string &message);

}  // namespace eigentrack::host
