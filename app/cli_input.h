#pragma once
// What every fescycle command shares when reading its arguments: the --setup and
// --pattern options with their defaults, bounded numbers, and the invalid-input exit.
#include <QCommandLineOption>
#include <QString>
#include <cstdint>
#include <string>

namespace fes::app {

QCommandLineOption setupOption();    // --setup FILE, default: the shipped default setup
QCommandLineOption patternOption();  // --pattern FILE, default: the shipped default pattern

QCommandLineOption musclesOption();  // --muscles N, default 2
QCommandLineOption seedOption();     // --seed N, default 1

// Empty when `text` is 2 or 3 (stored in *muscles), else the message naming the option.
std::string parseMuscles(const QString& text, int* muscles);
// Empty when `text` is a whole number in [0, 2^53] (stored in *seed), else the message.
std::string parseSeed(const QString& text, std::uint64_t* seed);

// Prints "fescycle <command>: <message>" on stderr and returns the invalid-input exit code.
int reportInvalidInput(const char* command, const std::string& message);

// A finite number within [lo, hi]; false otherwise.
bool parseBoundedNumber(const QString& text, double lo, double hi, double* out);
// A whole number within [lo, hi] (as a number: "20" and "2e1" count, "2.5" does not);
// false otherwise.
bool parseBoundedInteger(const QString& text, int lo, int hi, int* out);

}  // namespace fes::app
