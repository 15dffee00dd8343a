// eigentrackd's configuration on arbitrary bytes: the file (loadConfigFile)
// and, from the same bytes up to the first NUL or newline, a --set
// override (applyOverride). An accepted configuration is printed
// (formatConfig, --print-config), and the printed text must load back to
// the same configuration.

#include <cstring>

#include "eigentrack/firmware/config.hpp"
#include "fuzz_support.hpp"

using namespace eigentrack;
using eigentrack::firmware::DaemonConfig;

namespace {

constexpr int kPrinted = 16384;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static DaemonConfig config, again;
    static char printed[kPrinted], reprinted[kPrinted];
    static char assignment[1024];

    config = DaemonConfig();
    std::size_t n = 0;
    while (n < size && n + 1 < sizeof(assignment) && data[n] != '\0' && data[n] != '\n') ++n;
    std::memcpy(assignment, data, n);
    assignment[n] = '\0';
    const Status override = firmware::applyOverride(assignment, config);
    if (!override) fuzz::checkFailure(override);

    config = DaemonConfig();
    const Status loaded = firmware::loadConfigFile(fuzz::writeScratch("config.json", data, size), config);
    if (!loaded) {
        fuzz::checkFailure(loaded);
        return 0;
    }
    for (const char *text : {config.source, config.model.camera, config.model.skeleton, config.output.json})
        FUZZ_CHECK(strnlen(text, firmware::kMaxConfigString) < static_cast<std::size_t>(firmware::kMaxConfigString),
                   "a string without its NUL");
    const Status checked = firmware::checkConfig(config);
    if (!checked) fuzz::checkFailure(checked);

    const Status formatted = firmware::formatConfig(config, printed, sizeof(printed));
    FUZZ_CHECK(formatted.isOk(), "formatConfig: %s", formatted.message());
    again = DaemonConfig();
    const char *path = fuzz::writeScratch("config-printed.json", printed, std::strlen(printed));
    const Status reloaded = firmware::loadConfigFile(path, again);
    FUZZ_CHECK(reloaded.isOk(), "the printed configuration does not load: %s", reloaded.message());
    FUZZ_CHECK(firmware::formatConfig(again, reprinted, sizeof(reprinted)).isOk(), "formatConfig again");
    FUZZ_CHECK(std::strcmp(printed, reprinted) == 0, "the configuration changed through --print-config");
    return 0;
}
