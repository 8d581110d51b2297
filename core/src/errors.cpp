#include "syntune/core/errors.hpp"

#include <cstdio>
#include <cstdlib>
#include <utility>

namespace syntune {

namespace {

std::string joined(const std::string& outer, const std::string& inner) {
  if (inner.empty()) return outer;
  if (outer.empty()) return inner;
  return inner.front() == '[' ? outer + inner : outer + "." + inner;
}

std::string message(const Location& where, const std::string& detail, InputError::Form form) {
  const std::string at = where.text();
  if (at.empty()) return detail;
  switch (form) {
    case InputError::Form::equals:
      return at + " = " + detail;
    case InputError::Form::phrase:
      return at + " " + detail;
    case InputError::Form::colon:
      break;
  }
  return at + ": " + detail;
}

/// what() is a C string: a NUL from the input (a key "c1\u0000") would end the message there,
/// so it is written \x00, as the command line shows other control characters.
std::string without_nul(std::string text) {
  for (std::size_t i = text.find('\0'); i != std::string::npos; i = text.find('\0', i + 4))
    text.replace(i, 1, "\\x00");
  return text;
}

}  // namespace

Location Location::key(std::string_view key) const {
  return {source, joined(path, std::string(key))};
}

Location Location::index(std::size_t i) const {
  return {source, path + "[" + std::to_string(i) + "]"};
}

std::string Location::text() const {
  if (source.empty()) return path;
  return path.empty() ? source : source + ": " + path;
}

InputError::InputError(const std::string& message)
    : std::runtime_error(without_nul(message)), detail_(without_nul(message)) {}

InputError::InputError(Location where, std::string detail, Form form)
    : InputError(where, detail, form, message(where, detail, form)) {}

InputError::InputError(Location where, std::string detail, Form form, std::string text)
    : std::runtime_error(without_nul(std::move(text))),
      where_(std::move(where)),
      detail_(without_nul(std::move(detail))),
      form_(form) {}

InputError InputError::worded(Location where, std::string detail, std::string text) {
  InputError e(std::move(where), std::move(detail), Form::colon, std::move(text));
  e.worded_ = true;
  return e;
}

InputError InputError::within(const Location& outer) const {
  if (where_.source.empty()) {
    return InputError(Location{outer.source, joined(outer.path, where_.path)}, detail_, form_);
  }
  return InputError(outer, what());
}

InputError InputError::relocated(Location where) const {
  return InputError(std::move(where), detail_, form_);
}

InputError InputError::noted(const std::string& note) const {
  if (worded_) return worded(where_, detail_ + note, what() + note);
  return InputError(where_, detail_ + note, form_);
}

void demand_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "syntune internal error: '%s' failed at %s:%d\n", condition, file, line);
  std::abort();
}

std::string printable(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return out;
}

}  // namespace syntune
