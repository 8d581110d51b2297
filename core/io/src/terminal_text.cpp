// Text from input files as it may reach a terminal (terminal_text.hpp).
#include "syntune/io/terminal_text.hpp"

namespace syntune {

namespace {

// The length of the well-formed UTF-8 sequence at text[i] and its code point, or 0 for a byte
// that starts none (a lone continuation byte, an overlong form, a surrogate, beyond U+10FFFF,
// a sequence cut short).
std::size_t utf8_sequence(std::string_view text, std::size_t i, char32_t& cp) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[i + k]); };
  const unsigned char c = byte(0);
  std::size_t n = 0;
  if (c < 0x80) {
    cp = c;
    return 1;
  }
  if (c >= 0xc2 && c <= 0xdf) {
    n = 2;
    cp = c & 0x1f;
  } else if (c >= 0xe0 && c <= 0xef) {
    n = 3;
    cp = c & 0x0f;
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (byte(k) & 0x3f);
  }
  const char32_t least = n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
  if (cp < least || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
  return n;
}

// What a terminal acts on or reorders instead of showing: C0 (but the newline), DEL, C1 (an
// 8-bit CSI among them), and the bidirectional marks, embeddings, overrides and isolates.
bool acts_on_terminal(char32_t cp, bool keep_line_breaks) {
  return (cp < 0x20 && (cp != '\n' || !keep_line_breaks)) || (cp >= 0x7f && cp <= 0x9f) ||
         cp == 0x061c || cp == 0x200e || cp == 0x200f || (cp >= 0x202a && cp <= 0x202e) ||
         (cp >= 0x2066 && cp <= 0x2069);
}

std::string shown_safely(std::string_view text, bool keep_line_breaks) {
  static const char* hex = "0123456789abcdef";
  const auto shown = [&](std::string& out, unsigned char c) {
    out += "\\x";
    out += hex[c >> 4];
    out += hex[c & 15];
  };
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const std::size_t n = utf8_sequence(text, i, cp);
    if (n == 0) {  // not UTF-8: the byte as \xHH, and the next one starts afresh
      shown(out, static_cast<unsigned char>(text[i++]));
      continue;
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (acts_on_terminal(cp, keep_line_breaks))
        shown(out, static_cast<unsigned char>(text[i + k]));
      else
        out += text[i + k];
    }
    i += n;
  }
  return out;
}

}  // namespace

std::string terminal_safe(std::string_view text) {
  return shown_safely(text, true);
}

std::string terminal_safe_line(std::string_view text) {
  return shown_safely(text, false);
}

}  // namespace syntune
