// A periodic MIP texture of one colour: every filter and method must return that colour.
#pragma once
#include <parvo/pyramid.h>
#include <parvo/texture.h>

namespace parvo::test {

inline Texture constant_texture(float r, float g, float b) {
    Image img(16, 16, 3, DataType::float32);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) img.set(x, y, 0, r), img.set(x, y, 1, g), img.set(x, y, 2, b);
    PyramidOptions po;
    po.wrap = Wrap{WrapMode::periodic, WrapMode::periodic};
    return Texture(build_mip(img, po));
}

}  // namespace parvo::test
