#pragma once
// Locating bundled sample data from tests: ctest sets EIGENTRACK_DATA to the
// repository's data/ folder and EIGENTRACK_SHARED_DATA to ../shared/data.

#include <string>

namespace eigentrack::test {

// Path of a file under the repository's data/ folder.
std::string dataPath(const std::string &relative);
// Path of a file under ../shared/data, or "" when the shared data is absent.
std::string sharedDataPath(const std::string &relative);
// A fresh, empty temporary directory for one test.
std::string makeTempDir(const std::string &tag);
// Writes text to a file; returns its path.
std::string writeFile(const std::string &path, const std::string &text);

}  // namespace eigentrack::test
