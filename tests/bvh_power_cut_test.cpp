// BvhWriter's promise for a power cut (docs/firmware.md, "A power cut"):
// whatever the disk kept, the file is a valid BVH of complete frames, and
// after every flush() it holds every frame written before it.
//
// Without a block device that drops unsynced writes, the test records the
// writer's real system calls with strace (write, lseek, fdatasync on the
// BVH's descriptor) and replays them on a model of the disk: at every
// fdatasync the image becomes durable; between two of them, the kernel may
// have written any subset of the dirty 4 KiB pages, in any order. Every such
// state is read back with the core's BvhReader. A count patched before the
// frames it covers are durable fails here, as it would on the card.
#include "eigentrack/bvh.hpp"

#include "test_data.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace eigentrack;

namespace {

constexpr const char *kChildVariable = "EIGENTRACK_BVH_POWER_CUT_CHILD";
constexpr int kFrames = 12;
constexpr int kFlushEvery = 3;
constexpr std::size_t kPage = 4096;

// The frames the traced child writes: the first kFrames of the CMU clip.
std::vector<std::vector<double>> clipFrames(BvhReader &reader)
{
    std::vector<std::vector<double>> frames;
    if (!reader.open(test::dataPath("cmu/131_01.bvh").c_str())) return frames;
    for (int f = 0; f < kFrames; ++f) {
        std::vector<double> channels(static_cast<std::size_t>(reader.skeleton().channelCount()));
        if (!reader.readFrame(channels.data())) break;
        frames.push_back(std::move(channels));
    }
    return frames;
}

// Runs before main in the re-executed test binary: writes the recording the
// way eigentrackd does (a flush right after the header, then every
// kFlushEvery frames) and exits.
[[maybe_unused]] const bool childRan = [] {
    const char *path = std::getenv(kChildVariable);
    if (path == nullptr) return false;
    static BvhReader reader;
    const std::vector<std::vector<double>> frames = clipFrames(reader);
    static BvhWriter writer;
    bool ok = frames.size() == kFrames && writer.open(path, reader.skeleton(), reader.frameTime()) && writer.flush();
    for (int f = 0; ok && f < kFrames; ++f) {
        ok = static_cast<bool>(writer.writeFrame(frames[static_cast<std::size_t>(f)].data()));
        if (ok && (f + 1) % kFlushEvery == 0) ok = static_cast<bool>(writer.flush());
    }
    ok = ok && writer.close();
    std::fflush(stdout);
    _exit(ok ? 0 : 3);
}();

std::string decodeHex(const std::string &quoted)
{
    std::string bytes;
    for (std::size_t i = 0; i < quoted.size(); ++i) {
        if (quoted[i] == '\\' && i + 3 < quoted.size() && quoted[i + 1] == 'x') {
            bytes.push_back(static_cast<char>(std::stoi(quoted.substr(i + 2, 2), nullptr, 16)));
            i += 3;
        } else {
            bytes.push_back(quoted[i]);
        }
    }
    return bytes;
}

struct Write {
    std::size_t offset;
    std::string bytes;
};

// One step of the traced file's life: a write at an offset, or a sync.
struct Step {
    bool sync = false;
    Write write;
};

// Parses strace -xx output for the descriptor that opened `path`.
bool parseTrace(const std::string &log, const std::string &path, std::vector<Step> &steps, std::string &why)
{
    // strace pads the result: "close(3)     = 0".
    static const std::regex resultPattern("\\)\\s+=\\s+(-?[0-9]+)");
    std::istringstream in(log);
    std::string line;
    int fd = -1;
    std::size_t position = 0;
    while (std::getline(in, line)) {
        std::smatch ended;
        if (!std::regex_search(line, ended, resultPattern)) continue;
        const long result = std::stol(ended[1].str());
        if (line.rfind("openat(", 0) == 0) {
            const std::size_t a = line.find('"'), b = line.find('"', a + 1);
            if (a != std::string::npos && b != std::string::npos && decodeHex(line.substr(a + 1, b - a - 1)) == path)
                fd = static_cast<int>(result);
            continue;
        }
        if (fd < 0) continue;
        // "write(3, ...", "fdatasync(3)": the call and its first argument.
        const std::size_t paren = line.find('(');
        if (paren == std::string::npos) continue;
        const std::string call = line.substr(0, paren);
        const std::size_t end = line.find_first_of(",)", paren);
        if (line.substr(paren + 1, end - paren - 1) != std::to_string(fd)) continue;
        if (call == "write") {
            const std::size_t a = line.find('"'), b = line.rfind('"');
            std::string bytes = decodeHex(line.substr(a + 1, b - a - 1));
            if (result < 0 || static_cast<std::size_t>(result) != bytes.size()) {
                why = "short or failed write: " + line;
                return false;
            }
            steps.push_back(Step{false, Write{position, bytes}});
            position += bytes.size();
        } else if (call == "lseek") {
            if (result < 0) {
                why = "failed lseek: " + line;
                return false;
            }
            position = static_cast<std::size_t>(result);
        } else if (call == "fdatasync" || call == "fsync") {
            if (result == 0) steps.push_back(Step{true, {}});
        } else if (call == "close") {
            fd = -1;
        } else {
            why = "unexpected call on the file: " + line;
            return false;
        }
    }
    return true;
}

// The dirty pages of the writes since the last sync, as (page index -> the
// page's contents after all of them).
std::map<std::size_t, std::string> dirtyPages(const std::string &durable, const std::vector<Write> &pending,
                                              std::string &latest)
{
    latest = durable;
    for (const Write &w : pending) {
        if (latest.size() < w.offset + w.bytes.size()) latest.resize(w.offset + w.bytes.size(), '\0');
        latest.replace(w.offset, w.bytes.size(), w.bytes);
    }
    std::map<std::size_t, std::string> pages;
    for (const Write &w : pending)
        for (std::size_t p = w.offset / kPage; p * kPage < w.offset + w.bytes.size(); ++p)
            pages[p] = latest.substr(p * kPage, kPage);
    return pages;
}

// Reads a disk state back: "" when it is a valid BVH of complete frames,
// each equal to the one written; otherwise what is wrong. `counted` gets
// its frame count.
std::string readBack(const std::string &state, const std::vector<std::vector<double>> &written, int &counted)
{
    static BvhReader reader;
    const Status opened = reader.openMemory(state.data(), state.size(), "state.bvh");
    if (!opened) return opened.message();
    counted = reader.frameCount();
    std::vector<double> channels(static_cast<std::size_t>(reader.skeleton().channelCount()));
    for (int f = 0; f < counted; ++f) {
        const Status read = reader.readFrame(channels.data());
        if (!read) return read.message();
        if (f >= static_cast<int>(written.size()) || channels != written[static_cast<std::size_t>(f)])
            return "frame " + std::to_string(f) + " differs from the one written";
    }
    reader.close();
    return "";
}

}  // namespace

TEST(BvhPowerCut, EveryStateTheDiskCanKeepIsAValidRecording)
{
    if (std::system("strace -V >/dev/null 2>&1") != 0) FAIL() << "strace is missing (tools/scripts/setup.sh installs it)";
    const std::string dir = test::makeTempDir("bvh-power-cut");
    const std::string path = dir + "/recording.bvh", log = dir + "/trace.log";
    const std::string command = std::string(kChildVariable) + "='" + path + "' strace -qq -xx -s 1000000 -o '" + log +
                                "' -e trace=openat,write,lseek,fdatasync,fsync,close /proc/" +
                                std::to_string(getpid()) + "/exe";
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command << " -> " << status;

    std::ifstream traceFile(log);
    const std::string trace((std::istreambuf_iterator<char>(traceFile)), std::istreambuf_iterator<char>());
    std::vector<Step> steps;
    std::string why;
    ASSERT_TRUE(parseTrace(trace, path, steps, why)) << why;

    static BvhReader source;
    const std::vector<std::vector<double>> written = clipFrames(source);
    ASSERT_EQ(written.size(), static_cast<std::size_t>(kFrames));
    std::ifstream finalFile(path, std::ios::binary);
    const std::string finalBytes((std::istreambuf_iterator<char>(finalFile)), std::istreambuf_iterator<char>());

    std::string durable;
    std::vector<Write> pending;
    int syncs = 0, statesChecked = 0, promised = 0;
    // The frames every flush promised: after the n-th completed flush (two
    // syncs each, the first one in open's flush), kFlushEvery·(n − 1).
    auto checkStates = [&](bool afterSync) {
        std::string latest;
        const std::map<std::size_t, std::string> pages = dirtyPages(durable, pending, latest);
        std::vector<std::size_t> indices;
        for (const auto &entry : pages) indices.push_back(entry.first);
        ASSERT_LE(indices.size(), 16u) << "too many dirty pages to try every subset";
        for (unsigned subset = 0; subset < (1u << indices.size()); ++subset) {
            std::string state = durable;
            for (std::size_t k = 0; k < indices.size(); ++k) {
                if (!(subset & (1u << k))) continue;
                const std::string &page = pages.at(indices[k]);
                const std::size_t at = indices[k] * kPage;
                if (state.size() < at + page.size()) state.resize(at + page.size(), '\0');
                state.replace(at, page.size(), page);
            }
            // The size is metadata: a cut may keep it at the durable size or
            // at the latest, whatever pages made it.
            for (const std::size_t size : {durable.size(), latest.size()}) {
                std::string cut = state;
                cut.resize(size, '\0');
                int counted = -1;
                const std::string error = readBack(cut, written, counted);
                ++statesChecked;
                if (syncs == 0) continue;  // before the first sync the file may be empty or partial
                ASSERT_EQ(error, "") << "after " << syncs << " syncs, pages subset " << subset << " of "
                                     << indices.size() << (afterSync ? " (at a sync)" : "");
                ASSERT_GE(counted, promised) << "a flushed frame was lost after " << syncs << " syncs";
            }
        }
    };
    for (const Step &step : steps) {
        checkStates(false);
        if (::testing::Test::HasFatalFailure()) return;
        if (!step.sync) {
            pending.push_back(step.write);
            continue;
        }
        std::string latest;
        dirtyPages(durable, pending, latest);
        durable = latest;
        pending.clear();
        ++syncs;
        // flush() syncs twice: the frames, then the count that covers them.
        if (syncs % 2 == 0) promised = kFlushEvery * (syncs / 2 - 1);
    }
    checkStates(true);
    // The replay must end where the real file did, or the model is wrong.
    std::string latest;
    dirtyPages(durable, pending, latest);
    EXPECT_EQ(latest, finalBytes);
    EXPECT_EQ(syncs, 2 * (1 + kFrames / kFlushEvery));
    EXPECT_GT(statesChecked, 2 * syncs);
    RecordProperty("states_checked", statesChecked);
}
