// eigentrack inspect: prints what a posture basis file holds (docs/training.md).
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "eigentrack/basis_file.hpp"
#include "eigentrack/host/cli.hpp"
#include "eigentrack/host/posture_data.hpp"

namespace eigentrack::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kSpectrumRowsByDefault = 12;

// The header words before the joint table (basis_file.hpp), for display:
// readBasisFile has already checked them.
struct FileHeader {
    std::uint32_t version = 0;
    std::uint32_t scalar = 0;
};

FileHeader readFileHeader(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    unsigned char bytes[20] = {};
    in.read(reinterpret_cast<char *>(bytes), sizeof bytes);
    auto word = [&bytes](int at) {
        return static_cast<std::uint32_t>(bytes[at]) | static_cast<std::uint32_t>(bytes[at + 1]) << 8 |
               static_cast<std::uint32_t>(bytes[at + 2]) << 16 | static_cast<std::uint32_t>(bytes[at + 3]) << 24;
    };
    return {word(8), word(16)};
}

// The share of a frame's variance that the dynamics do not predict from the
// previous frame: trace(Q) / trace(S).
double unpredictedShare(const EigenBasis &basis)
{
    const double total = basis.eigenvalues().sum();
    return total > 0 ? basis.innovation().trace() / total : 0.0;
}

int run(const host::CommandLine &cl, const std::string &path)
{
    auto basis = std::make_unique<EigenBasis>();
    const Status status = readBasisFile(path.c_str(), *basis);
    if (!status) throw std::runtime_error(status.message());
    const FileHeader header = readFileHeader(path);

    std::printf("file          %s: %ju bytes, format version %u, %s\n", path.c_str(),
                static_cast<std::uintmax_t>(fs::file_size(path)), header.version,
                header.scalar == static_cast<std::uint32_t>(BasisScalar::Float32) ? "float32" : "float64");
    std::printf("posture       m = %d parameters: %d joints x 3, skeleton signature 0x%08x\n", basis->size(),
                basis->jointCount(), basis->signature());
    std::printf("joints       ");
    for (int i = 0; i < basis->jointCount(); ++i)
        std::printf("%s%s", i % 8 == 0 && i > 0 ? "\n              " : " ", basis->jointName(i));
    std::printf("\n");
    const BasisProvenance &provenance = basis->provenance();
    std::printf("training      %llu frames from %u files\n", static_cast<unsigned long long>(provenance.frames),
                provenance.files);
    std::printf("provenance\n");
    std::string text = provenance.text;
    for (std::size_t begin = 0; begin < text.size();) {
        const std::size_t end = text.find('\n', begin);
        std::printf("    %s\n", text.substr(begin, end - begin).c_str());
        if (end == std::string::npos) break;
        begin = end + 1;
    }
    if (basis->contributionRatioTarget() > 0)
        std::printf("kept          l = %d of %d (contribution %.2f%%, chosen for %.4g%%)\n", basis->kept(),
                    basis->size(), 100.0 * basis->contribution(basis->kept()),
                    100.0 * basis->contributionRatioTarget());
    else
        std::printf("kept          l = %d of %d (contribution %.2f%%, chosen by count)\n", basis->kept(),
                    basis->size(), 100.0 * basis->contribution(basis->kept()));
    std::printf("residual      %.4g rad^2 mean variance beyond l (probabilistic PCA)\n",
                basis->residualVariance(basis->kept()));
    std::printf("dynamics      learnt at %g frames/s; %.2f%% of a frame's variance is not predicted from the "
                "previous frame\n",
                basis->frameRate(), 100.0 * unpredictedShare(*basis));
    std::printf("spectrum\n");
    host::writeSpectrumTable(std::cout, *basis, cl.flagSet("all") ? 0 : kSpectrumRowsByDefault);
    std::cout.flush();
    if (cl.has("plot")) {
        host::plotSpectrum(cl.get("plot"), *basis, "posture eigenvalue spectrum of " + fs::path(path).filename().string());
        std::printf("plot          %s\n", cl.get("plot").c_str());
    }
    if (cl.has("header")) {
        const std::string header = cl.get("header");
        const Status written = writeBasisHeader(*basis, header.c_str(), cl.get("symbol").c_str());
        if (!written) throw std::runtime_error(header + ": " + written.message());
        std::printf("header        %s (symbol %s)\n", header.c_str(), cl.get("symbol").c_str());
    }
    return 0;
}

}  // namespace

int inspect(int argc, char **argv)
{
    host::CommandLine cl("inspect",
                         "Prints a posture basis file (.etb): header, joints, training provenance, the kept\n"
                         "eigenvectors and the eigenvalue spectrum.\n"
                         "usage: eigentrack inspect model.etb [--all] [--plot spectrum.png] [--header basis.hpp --symbol NAME]");
    cl.option("basis", "the .etb file (or give it as the first argument)")
        .flag("all", "list every eigenvalue, not only the first 12")
        .option("plot", "write the spectrum as a PNG (needs gnuplot)")
        .option("header", "also write the basis as a C++ header of constexpr arrays (as train --header)")
        .option("symbol", "the name of the BasisTables object in --header", "kPostureBasis");
    // `inspect model.etb`: the file may come first, without an option name.
    const bool positional = argc > 1 && std::strncmp(argv[1], "--", 2) != 0;
    if (!cl.parse(argc, argv, positional ? 2 : 1)) return cl.helpShown() ? 0 : 2;
    const std::string path = positional ? std::string(argv[1]) : cl.get("basis");
    if (path.empty()) return host::fail("inspect", "which basis file? (eigentrack inspect model.etb)");
    try {
        return run(cl, path);
    } catch (const std::exception &e) {
        return host::fail("inspect", e.what());
    }
}

}  // namespace eigentrack::cli
