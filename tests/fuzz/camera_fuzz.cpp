// loadCamera on arbitrary bytes (camera.json), as the tools and eigentrackd
// read it: from a file. What it accepts must be a usable camera and must
// come back unchanged through saveCamera.

#include <cmath>
#include <cstring>

#include <Eigen/LU>

#include "eigentrack/camera.hpp"
#include "eigentrack/capacity.hpp"
#include "fuzz_support.hpp"

using namespace eigentrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const char *path = fuzz::writeScratch("camera.json", data, size);
    const Expected<Camera> loaded = loadCamera(path);
    if (!loaded) {
        fuzz::checkFailure(loaded.status());
        return 0;
    }
    const Camera &camera = *loaded;
    FUZZ_CHECK(camera.width >= 1 && camera.width <= kMaxImageWidth, "width %d", camera.width);
    FUZZ_CHECK(camera.height >= 1 && camera.height <= kMaxImageHeight, "height %d", camera.height);
    FUZZ_CHECK(std::isfinite(camera.fx) && camera.fx > 0 && std::isfinite(camera.fy) && camera.fy > 0, "fx %g fy %g",
               camera.fx, camera.fy);
    FUZZ_CHECK(std::isfinite(camera.cx) && std::isfinite(camera.cy), "cx %g cy %g", camera.cx, camera.cy);
    FUZZ_CHECK(camera.R.allFinite() && camera.t.allFinite(), "non-finite extrinsics");
    FUZZ_CHECK(std::abs(camera.R.determinant() - 1.0) < 1e-3, "det R = %g", camera.R.determinant());

    // What the tracker does with it first: pyramid levels and rays.
    for (int level = 0; level < kMaxPyramidLevels; ++level) {
        const Camera scaled = camera.scaled(std::ldexp(1.0, -level));
        FUZZ_CHECK(scaled.width >= 1 && scaled.height >= 1, "level %d: %d x %d", level, scaled.width, scaled.height);
    }
    (void)camera.rayDirection(camera.cx, camera.cy);

    const char *again = fuzz::scratchPath("camera-saved.json");
    const Status saved = saveCamera(again, camera);
    FUZZ_CHECK(saved.isOk(), "saveCamera: %s", saved.message());
    const Expected<Camera> reloaded = loadCamera(again);
    FUZZ_CHECK(reloaded.isOk(), "the saved camera does not load: %s", reloaded.status().message());
    const Camera &back = *reloaded;
    FUZZ_CHECK(back.width == camera.width && back.height == camera.height && back.fx == camera.fx &&
                   back.fy == camera.fy && back.cx == camera.cx && back.cy == camera.cy && back.R == camera.R &&
                   back.t == camera.t,
               "the camera changed through saveCamera");
    return 0;
}
