// eigentrack train: learns the posture eigenbasis from motion capture
// (docs/training.md).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "eigentrack/basis_file.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/host/posture_data.hpp"

namespace eigentrack::cli {

namespace {

namespace fs = std::filesystem;

void check(const Status &status, const std::string &context)
{
    if (!status.isOk()) throw std::runtime_error(context + ": " + status.message());
}

// SOURCE_DATE_EPOCH (reproducible-builds.org) fixes the date, so that the
// same data and options give the same file byte for byte.
std::string utcNow()
{
    std::time_t now = std::time(nullptr);
    if (const char *epoch = std::getenv("SOURCE_DATE_EPOCH")) {
        char *end = nullptr;
        const long long seconds = std::strtoll(epoch, &end, 10);
        if (*epoch && *end == '\0' && seconds >= 0) now = static_cast<std::time_t>(seconds);
    }
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    return text;
}

std::string join(const std::vector<std::string> &items, const std::string &separator)
{
    std::string text;
    for (const auto &item : items) text += (text.empty() ? "" : separator) + item;
    return text;
}

// Progress on stderr, at most once a second, for inputs that take a while.
class ProgressPrinter {
public:
    void operator()(const host::TrainingProgress &p)
    {
        const auto now = std::chrono::steady_clock::now();
        const bool last = p.filesDone == p.fileCount;
        if (!last && now - printed_ < std::chrono::seconds(1)) return;
        if (last && !shown_) return;  // quick inputs stay quiet
        printed_ = now;
        shown_ = !last;
        std::fprintf(stderr, "eigentrack train: pass %d/2 (%s): %d/%d files, %ld frames\n", p.pass,
                     p.pass == 1 ? "average rotations" : "statistics", p.filesDone, p.fileCount, p.frames);
    }

private:
    std::chrono::steady_clock::time_point printed_ = std::chrono::steady_clock::now();
    bool shown_ = false;
};

// What the basis remembers of its making (BasisProvenance::text).
std::string provenanceText(const host::CommandLine &cl, const host::PostureShard &shard, const EigenBasis *basis,
                           const std::string &date)
{
    std::vector<std::string> sources;
    for (const auto &in : cl.getAll("in")) sources.push_back(in);
    for (const auto &list : cl.getAll("list"))
        sources.push_back("list " + list + (cl.has("data") ? " in " + cl.get("data") : ""));
    for (const auto &merge : cl.getAll("merge")) sources.push_back("shard " + merge);
    std::string text = "eigentrack train " + date + "\n";
    text += "inputs: " + join(sources, ", ") + " (" + std::to_string(shard.files) + " files, " +
            std::to_string(shard.frames) + " frames)\n";
    char line[160];
    std::snprintf(line, sizeof line, "rate: %g frames/s%s\nmirror: %s\n", shard.statistics.frameRate(),
                  cl.has("rate") ? " (--rate: clips at other rates resampled)" : " (the clips' own)", shard.mirrored ? "yes" : "no");
    text += line;
    if (cl.has("fixed")) text += "fixed: defaults and " + cl.get("fixed") + "\n";
    if (cl.has("references")) text += "references: " + cl.get("references") + "\n";
    if (basis) {
        if (cl.has("components"))
            std::snprintf(line, sizeof line, "l = %d by count (contribution %.2f%%)\n", basis->kept(),
                          100.0 * basis->contribution(basis->kept()));
        else
            std::snprintf(line, sizeof line, "l = %d by contribution ratio %g (%.2f%%)\n", basis->kept(),
                          cl.getDouble("ratio"), 100.0 * basis->contribution(basis->kept()));
        text += line;
    }
    // The file names are the bulkiest part; the counts above always survive.
    if (text.size() >= static_cast<std::size_t>(kMaxBasisProvenance))
        text = text.substr(0, static_cast<std::size_t>(kMaxBasisProvenance) - 5) + "...\n";
    return text;
}

int run(const host::CommandLine &cl)
{
    const std::string out = cl.get("out"), header = cl.get("header"), shardOut = cl.get("shard-out");
    if (out.empty() && header.empty() && shardOut.empty())
        return host::fail("train", "give --out model.etb, --header basis.hpp or --shard-out stats.ets (see --help)");
    if (!cl.getAll("symbol").empty() && header.empty()) return host::fail("train", "--symbol needs --header");

    std::vector<std::string> inputs = cl.getAll("in");
    std::vector<std::string> files = inputs.empty() ? std::vector<std::string>() : host::expandBvhInputs(inputs);
    for (const auto &list : cl.getAll("list"))
        for (const auto &file : host::readSplitList(list, cl.get("data"))) files.push_back(file);
    const std::vector<std::string> merges = cl.getAll("merge");
    if (files.empty() && merges.empty())
        return host::fail("train", "nothing to train on: give --in, --list or --merge (see --help)");

    host::TrainingOptions options;
    if (cl.has("rate")) {
        options.rate = cl.getDouble("rate");
        if (!(options.rate > 0)) return host::fail("train", "--rate must be positive, got " + cl.get("rate"));
    }
    options.mirror = cl.flagSet("mirror");
    options.mirrorTolerance = cl.getDouble("mirror-tolerance");
    options.fixedJoints = cl.get("fixed");
    if (cl.has("references")) host::readReferences(cl.get("references"), options.referenceJoints, options.references);
    ProgressPrinter printer;
    options.progress = [&printer](const host::TrainingProgress &p) { printer(p); };

    std::unique_ptr<host::PostureShard> shard;
    if (!files.empty()) shard = host::accumulatePostureData(files, options);
    for (const auto &merge : merges) {
        std::unique_ptr<host::PostureShard> other = host::readPostureShard(merge);
        if (!shard) shard = std::move(other);
        else host::mergePostureShards(*shard, *other, merge);
    }
    std::printf("training data  %u files, %llu frames at %g frames/s%s, %d posture parameters (%zu joints)\n",
                shard->files, static_cast<unsigned long long>(shard->frames), shard->statistics.frameRate(),
                shard->mirrored ? " (mirrored copies included)" : "", shard->statistics.postureSize(),
                shard->jointNames.size());
    const std::vector<std::string> still = host::motionlessJoints(*shard);
    if (!still.empty())
        std::fprintf(stderr,
                     "eigentrack train: warning: %s never move%s in the training data; --fixed %s leaves them out of "
                     "the basis, which can say nothing of them\n",
                     join(still, ", ").c_str(), still.size() == 1 ? "s" : "", join(still, ",").c_str());
    if (!shardOut.empty()) {
        host::writePostureShard(shardOut, *shard);
        std::printf("shard          %s\n", shardOut.c_str());
    }
    if (out.empty() && header.empty()) return 0;

    BasisOptions basisOptions;
    basisOptions.contributionRatio = cl.getDouble("ratio");
    if (cl.has("components")) {
        basisOptions.components = cl.getInt("components");
        if (basisOptions.components <= 0 || basisOptions.components > shard->statistics.postureSize())
            return host::fail("train", "--components must be in 1.." + std::to_string(shard->statistics.postureSize()) +
                                           ", got " + cl.get("components"));
    } else if (!(basisOptions.contributionRatio > 0 && basisOptions.contributionRatio <= 1)) {
        return host::fail("train", "--ratio must be in (0, 1], got " + cl.get("ratio"));
    }
    // l is known only once the spectrum is, so the provenance that names it
    // needs a second (cheap) build.
    const std::string date = utcNow();
    auto basis = std::make_unique<EigenBasis>();
    host::buildBasis(*shard, basisOptions, provenanceText(cl, *shard, nullptr, date), *basis);
    host::buildBasis(*shard, basisOptions, provenanceText(cl, *shard, basis.get(), date), *basis);

    std::printf("kept           l = %d of %d eigenvectors (contribution %.2f%%)\n", basis->kept(), basis->size(),
                100.0 * basis->contribution(basis->kept()));
    host::writeSpectrumTable(std::cout, *basis, basis->kept() + 3);
    std::cout.flush();
    if (!out.empty()) {
        check(writeBasisFile(*basis, out.c_str(), cl.flagSet("float32") ? BasisScalar::Float32 : BasisScalar::Float64),
              out);
        std::printf("basis          %s (%ju bytes)\n", out.c_str(), static_cast<std::uintmax_t>(fs::file_size(out)));
    }
    if (!header.empty()) {
        check(writeBasisHeader(*basis, header.c_str(), cl.get("symbol").c_str()), header);
        std::printf("header         %s (symbol %s)\n", header.c_str(), cl.get("symbol").c_str());
    }
    if (cl.has("plot")) {
        host::plotSpectrum(cl.get("plot"), *basis,
                           "posture eigenvalue spectrum (" + std::to_string(shard->frames) + " frames)");
        std::printf("plot           %s\n", cl.get("plot").c_str());
    }
    return 0;
}

}  // namespace

int train(int argc, char **argv)
{
    host::CommandLine cl("train",
                         "Learns the posture eigenbasis from BVH motion capture: the average rotation of every\n"
                         "posture joint (pass 1), then the mean, covariance and frame-to-frame dynamics of the\n"
                         "posture vectors (pass 2), eigen-decomposed into an .etb basis; see docs/training.md.");
    cl.option("in", "a BVH file, or a folder of them (all *.bvh below it, sorted); repeatable")
        .option("list", "a split list: one BVH file name per line, '#' comments; repeatable")
        .option("data", "folder the names of --list are relative to")
        .option("out", "write the basis to this .etb file")
        .option("ratio", "keep the fewest eigenvectors reaching this contribution ratio", "0.97")
        .option("components", "keep exactly this many eigenvectors instead")
        .option("rate", "resample every clip to this frame rate first (default: the clips' own, which must agree)")
        .flag("mirror", "also train on the left/right mirror image of every clip")
        .option("mirror-tolerance", "largest rest-offset mismatch --mirror accepts, as a share of the offset", "0.15")
        .option("fixed", "comma-separated joints to leave out, in addition to the default fixed joints")
        .option("plot", "write the eigenvalue spectrum and cumulative contribution ratio as a PNG (needs gnuplot)")
        .option("header", "also write the basis as a C++ header of constexpr arrays")
        .option("symbol", "the name of the BasisTables object in --header", "kPostureBasis")
        .flag("float32", "store the .etb scalars as float32 (half the size)")
        .option("shard-out", "write the accumulated statistics to this .ets shard file")
        .option("merge", "add the statistics of this .ets shard (see docs/training.md); repeatable")
        .option("references", "take the posture relative to the reference rotations of this .ets or .etb file "
                              "(what makes shards mergeable)");
    if (!cl.parse(argc, argv)) return cl.helpShown() ? 0 : 2;
    try {
        return run(cl);
    } catch (const std::exception &e) {
        return host::fail("train", e.what());
    }
}

}  // namespace eigentrack::cli
