// A 512² texture file and a one-plane scene file facing the camera: the simple scenes of the
// scene file, texneeds and texbuild tests, whose known answers follow from the distance.
#pragma once
#include <parvo/io.h>
#include <parvo/scene_file.h>

#include "test_util.h"

#include <cmath>
#include <string>
#include <unistd.h>

namespace parvo::test {

// The 512² texture file the plane shows (one repeat per unit), made once per process.
inline std::string texture_file() {
    static const std::string path = [] {
        // One folder per process: ctest runs the test cases as parallel processes.
        const auto dir = temp_dir("scene_file_" + std::to_string(::getpid()));
        const std::string p = (dir / "t512.png").string();
        write_image(p, random_image(512, 512, 3, DataType::uint8, 7));
        return p;
    }();
    return path;
}

// A 512x384, 60° view of a plane facing the camera at `distance`, sampled with `method`.
inline Json plane_scene(double distance, const std::string& method = "trilinear") {
    Json j = Json::parse(R"({"camera": {"resolution": [512, 384], "fov": 60},
                             "objects": [{"shape": "plane", "angle": 0, "tiles": 1,
                                          "material": {"texture": {"wrap": "periodic"}}}]})");
    j["sampling"]["method"] = method;
    j["objects"][0]["distance"] = distance;
    j["objects"][0]["material"]["texture"]["file"] = texture_file();
    return j;
}

// Distance at which one texel of the 512² texture covers one pixel of the 384-pixel-high, 60°
// view: 2·d·tan 30° world units over 384 pixels = 1/512 per pixel.
inline const double kOne = 384.0 / (512.0 * 2.0 * std::tan(M_PI / 6));

}  // namespace parvo::test
