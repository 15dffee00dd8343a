// eigentrack complete-bench: the completion benchmark on held-out motion
// capture (docs/completion-benchmark.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "eigentrack/basis_file.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/host/completion_benchmark.hpp"
#include "eigentrack/host/posture_data.hpp"
#include "eigentrack/shape.hpp"
#include "eigentrack/tracking_setup.hpp"

namespace eigentrack::cli {

namespace {

namespace fs = std::filesystem;

double mmPerUnit(const host::CommandLine &cl, const Skeleton &skeleton, std::string &source)
{
    if (cl.has("mm-per-unit")) {
        source = "--mm-per-unit";
        const double mm = cl.getDouble("mm-per-unit");
        if (!(mm > 0)) throw std::runtime_error("--mm-per-unit must be positive, got " + cl.get("mm-per-unit"));
        return mm;
    }
    if (cl.has("shape")) {
        Expected<BodyShape> shape = loadShape(cl.get("shape").c_str(), skeleton);
        if (!shape) throw std::runtime_error(shape.status().message());
        source = cl.get("shape");
        return shape->mmPerUnit;
    }
    source = "estimated from the skeleton's height";
    return estimateMmPerUnit(skeleton);
}

// --variant LABEL:KEY=VALUE,...: a temporal row with options other than the
// core's defaults, for sweeps.
host::BenchmarkMethod temporalVariant(const std::string &variant)
{
    const std::size_t colon = variant.find(':');
    host::BenchmarkMethod method;
    method.label = variant.substr(0, colon);
    method.kind = host::BenchmarkMethod::Kind::Core;
    method.options.method = CompletionMethod::Temporal;
    method.target = host::BenchmarkMethod::Target::Temporal;
    for (const auto &item : host::splitList(colon == std::string::npos ? "" : variant.substr(colon + 1))) {
        const auto [key, value] = host::nameNumber("--variant " + variant, item);
        const Status set = applyCompletionSetting(method.options, key.c_str(), value);
        if (!set) throw std::runtime_error("--variant " + variant + ": " + set.message());
    }
    return method;
}

int run(const host::CommandLine &cl)
{
    const std::string basisPath = cl.get("basis");
    if (basisPath.empty()) return host::fail("complete-bench", "--basis is required (see --help)");
    auto basis = std::make_unique<EigenBasis>();
    const Status loaded = readBasisFile(basisPath.c_str(), *basis);
    if (!loaded) throw std::runtime_error(loaded.message());

    std::vector<std::string> files;
    if (!cl.getAll("in").empty()) files = host::expandBvhInputs(cl.getAll("in"));
    for (const auto &list : cl.getAll("list"))
        for (const auto &file : host::readSplitList(list, cl.get("data"))) files.push_back(file);
    if (files.empty()) return host::fail("complete-bench", "no test clips: give --in or --list (see --help)");

    std::vector<host::BenchmarkClip> clips;
    for (const auto &file : files) {
        host::Motion motion = host::loadMotion(file);
        if (std::fabs(motion.fps() - basis->frameRate()) > 1e-6 * basis->frameRate())
            motion = host::resampleMotion(motion, basis->frameRate());
        clips.push_back({file, std::move(motion)});
    }

    host::BenchmarkOptions options;
    options.masks.clear();
    for (const auto &name : host::splitList(cl.get("masks"))) options.masks.push_back(host::bodyMaskByName(name));
    options.gapSeconds = host::numberList("gaps", cl.get("gaps"));
    options.visibleSeconds = cl.getDouble("visible");
    options.methods = host::defaultBenchmarkMethods(host::numberList("shrinkage", cl.get("shrinkage")));
    for (double r : host::numberList("mean-reversion", cl.get("mean-reversion"))) {
        host::BenchmarkMethod method;
        method.label = "temporal r=" + std::to_string(r).substr(0, 5);
        method.kind = host::BenchmarkMethod::Kind::Core;
        method.options.method = CompletionMethod::Temporal;
        method.options.meanReversion = r;
        method.target = host::BenchmarkMethod::Target::Temporal;
        options.methods.push_back(method);
    }
    for (const auto &variant : cl.getAll("variant")) options.methods.push_back(temporalVariant(variant));
    if (cl.has("methods")) options.methods = host::selectBenchmarkMethods(options.methods, cl.get("methods"));
    std::string scaleSource;
    options.mmPerUnit = mmPerUnit(cl, clips.front().motion.skeleton, scaleSource);

    const host::BenchmarkResult result = host::runCompletionBenchmark(*basis, clips, options);

    std::printf("basis   %s: %ju bytes, m = %d, l = %d, trained on %llu frames of %u files at %g frames/s\n",
                basisPath.c_str(), static_cast<std::uintmax_t>(fs::file_size(basisPath)), basis->size(),
                basis->kept(), static_cast<unsigned long long>(basis->provenance().frames), basis->provenance().files,
                basis->frameRate());
    std::printf("test    %d clips, %ld frames at %g frames/s; gaps placed after every %g s of full visibility\n",
                result.clips, result.frames, result.frameRate, options.visibleSeconds);
    std::printf("scale   %.4g mm per unit (%s)\n\n", options.mmPerUnit, scaleSource.c_str());
    host::writeBenchmarkMarkdown(std::cout, result);
    std::cout.flush();
    if (cl.has("csv")) {
        std::ofstream csv(cl.get("csv"));
        if (!csv) throw std::runtime_error("cannot write " + cl.get("csv"));
        host::writeBenchmarkCsv(csv, result);
        csv.close();
        if (!csv) throw std::runtime_error("cannot write " + cl.get("csv"));
    }
    int failed = 0;
    for (const auto &row : result.rows) failed += row.hasTarget && !row.pass;
    std::printf("\ntargets %d of %d rows fail\n", failed,
                static_cast<int>(std::count_if(result.rows.begin(), result.rows.end(),
                                               [](const host::BenchmarkRow &r) { return r.hasTarget; })));
    return 0;
}

}  // namespace

int completeBench(int argc, char **argv)
{
    host::CommandLine cl("complete-bench",
                         "The completion benchmark: test clips with body parts hidden over gaps, completed by\n"
                         "every method and scored against the truth (RMSE in degrees of the hidden rotations,\n"
                         "MPJPE in mm of the points they move); see docs/completion-benchmark.md.");
    cl.option("basis", "the eigenbasis, trained on clips other than the test clips (.etb)")
        .option("in", "a test BVH file, or a folder of them; repeatable")
        .option("list", "a split list of test clips (data/split/*-test.txt); repeatable")
        .option("data", "folder the names of --list are relative to")
        .option("masks", "comma-separated body masks", "left-arm,right-leg,both-arms,head-neck")
        .option("gaps", "comma-separated gap lengths in seconds", "1,3")
        .option("visible", "seconds of full visibility before and after every gap", "1")
        .option("methods", "only these comma-separated rows (default: all)")
        .option("shrinkage", "extra regularised rows with these comma-separated shrinkages")
        .option("mean-reversion", "extra temporal rows with these comma-separated mean reversions")
        .option("variant", "an extra temporal row LABEL:KEY=VALUE,... with KEY r (mean reversion), obs-var, adaptive, "
                           "learn-dynamics (0/1), dynamics-prior, dynamics-half-life (frames), gap-refit (0/1), kappa "
                           "(dynamics shrinkage per parameter), blend (0/1), blend-prior, blend-half-life (gaps), "
                           "recent (frames); repeatable")
        .option("mm-per-unit", "millimetres per skeleton unit (default: --shape, else estimated)")
        .option("shape", "shape.json giving the millimetres per unit")
        .option("csv", "also write the table as CSV to this file");
    if (!cl.parse(argc, argv)) return cl.helpShown() ? 0 : 2;
    try {
        return run(cl);
    } catch (const std::exception &e) {
        return host::fail("complete-bench", e.what());
    }
}

}  // namespace eigentrack::cli
