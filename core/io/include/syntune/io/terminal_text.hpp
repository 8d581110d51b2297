#pragma once
// Text from input files (names, labels, keys, paths) as it may reach a terminal: shown,
// never acted on. The CLI prints every such text through these; a table built from names
// (the comparison's headline) escapes its cells first, so that its widths are those shown.
#include <string>
#include <string_view>

namespace syntune {

/// `text` as it may reach a terminal: control characters from input files and paths (ESC,
/// BEL, CR, … and the C1 controls U+0080–U+009F), the bidirectional marks, embeddings,
/// overrides and isolates, and every byte that is not part of well-formed UTF-8 (a lone 0x9b
/// is CSI to an 8-bit terminal) shown as \xHH instead of sent; line breaks kept. What it
/// returns is printable ASCII or well-formed UTF-8 it leaves alone: applied twice, it
/// changes nothing more.
std::string terminal_safe(std::string_view text);

/// One line of it (an error, a problem of validate, a verdict, a table cell): a line break
/// from an input file (a key, a value, a path quoted in the message) shown as \x0a as well,
/// so that input cannot add lines that look like the program's own.
std::string terminal_safe_line(std::string_view text);

}  // namespace syntune
