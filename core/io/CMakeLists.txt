# syntune::io — the file formats at the edge, shared by every layer above: JSON (strict
# reader, bounded depth), atomic writes and FNV-1a fingerprints, folder locks, CSV headers
# (RFC 4180), gnuplot run without a shell, HTML/Markdown tables and escaping, text
# shown on a terminal.
syntune_add_library(syntune_io io
  SOURCES
    src/atomic_file.cpp
    src/csv.cpp
    src/folder_lock.cpp
    src/gnuplot.cpp
    src/input_files.cpp
    src/json_reader.cpp
    src/report_table.cpp
    src/result_set.cpp
    src/terminal_text.cpp
  DEPENDS syntune::core nlohmann_json::nlohmann_json)
