#pragma once
// What a tuning job's and a Pareto job's checkpoints read alike (checkpoint.hpp,
// pareto_checkpoint.hpp): the document's frame and an entry's point. A checkpoint is data
// from outside, so every error names the file and the entry.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/optimisers/objective.hpp"

namespace syntune::tuner::detail {

/// A --resume folder that exists and is a folder, checked before any output folder is
/// made (which could be the same path). @throws InputError naming it.
void require_resume_folder(const std::filesystem::path& dir);

/// dir/checkpoint.json, checked: it exists and is an object with `format_key` = 1, an
/// array "evaluations" and a "job" equal to `job`. `kind` names the format in messages
/// ("syntune checkpoint", "syntune Pareto checkpoint").
/// @throws InputError naming the folder or the file.
nlohmann::json read_checkpoint_document(const std::filesystem::path& dir, const char* format_key,
                                        const char* kind, const nlohmann::json& job);

/// An entry's z: box.size() finite numbers, each inside the box.
/// @throws InputError at `at` naming the coordinate.
std::vector<double> read_checkpoint_point(const nlohmann::json& z, const optimisers::Box& box,
                                          const std::string& at);

}  // namespace syntune::tuner::detail
