#include "test_data.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace eigentrack::test {

namespace {
std::string envOr(const char *name, const std::string &fallback)
{
    const char *v = std::getenv(name);
    return v && *v ? std::string(v) : fallback;
}
}  // namespace

std::string dataPath(const std::string &relative)
{
    return envOr("EIGENTRACK_DATA", EIGENTRACK_SOURCE_DIR "/data") + "/" + relative;
}

std::string sharedDataPath(const std::string &relative)
{
    std::string p = envOr("EIGENTRACK_SHARED_DATA", EIGENTRACK_SOURCE_DIR "/../shared/data") + "/" + relative;
    return std::filesystem::exists(p) ? p : std::string();
}

std::string makeTempDir(const std::string &tag)
{
    // mkdtemp: unique across the processes ctest runs in parallel.
    std::string pattern = (std::filesystem::temp_directory_path() / ("eigentrack-" + tag + "-XXXXXX")).string();
    if (!mkdtemp(pattern.data())) std::abort();
    return pattern;
}

std::string writeFile(const std::string &path, const std::string &text)
{
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

}  // namespace eigentrack::test
