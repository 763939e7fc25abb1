// A program's output folder used again: before a run writes, the files an earlier run of the
// same program left there are removed, so a folder never shows an old run's pictures beside new
// results. Only names the program itself writes are touched; anything else stays.
#pragma once

#include <string>
#include <vector>

namespace armscye {

/// Removes from `dir` the entries whose names match one of `patterns`: a plain name, a name
/// with `*` wildcards (`fig11_case*.png`), or a folder name ending in '/' (`episodes/`, removed
/// with its content). Also removes the hidden temporaries of the atomic writers (".NAME.tmp")
/// of matching names. A missing `dir` is fine. Returns the number of entries removed; throws
/// std::runtime_error naming the path when one cannot be removed.
int clearOwnOutputs(const std::string& dir, const std::vector<std::string>& patterns);

/// True when `name` matches `pattern` (`*` matches any run of characters, also none).
bool matchesOutputPattern(const std::string& name, const std::string& pattern);

}  // namespace armscye
