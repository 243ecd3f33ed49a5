// Writes small valid images, one per format and type the readers handle, as fuzzing seeds.
#include <parvo/io.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: fuzz_make_seeds DIR\n");
        return 2;
    }
    const std::string dir = argv[1];
    auto image = [](int w, int h, int c, parvo::DataType t) {
        parvo::Image img(w, h, c, t);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int k = 0; k < c; ++k) img.set(x, y, k, float((x * 3 + y * 5 + k * 7) % 11) / 10.f);
        return img;
    };
    struct Seed {
        const char* name;
        int w, h, c;
        parvo::DataType type;
        const char* compression;
        int tile;
    };
    const Seed seeds[] = {
        {"rgb8.png", 5, 3, 3, parvo::DataType::uint8, "", 0},
        {"rgba16.png", 4, 2, 4, parvo::DataType::uint16, "", 0},
        {"grey.jpg", 8, 8, 1, parvo::DataType::uint8, "", 0},
        {"rgb.jpg", 9, 7, 3, parvo::DataType::uint8, "", 0},
        {"rgb8.tif", 4, 3, 3, parvo::DataType::uint8, "lzw", 0},
        {"float.tif", 3, 2, 1, parvo::DataType::float32, "zip", 0},
        {"tiled16.tif", 20, 18, 2, parvo::DataType::uint16, "", 16},
        {"half_zip.exr", 6, 5, 3, parvo::DataType::half, "zip", 0},
        {"float_piz_tiled.exr", 9, 7, 4, parvo::DataType::float32, "piz", 4},
        {"uint_none.exr", 3, 2, 1, parvo::DataType::uint32, "none", 0},
        {"half_rle.exr", 7, 3, 2, parvo::DataType::half, "rle", 0},
        {"half_b44a.exr", 8, 8, 3, parvo::DataType::half, "b44a", 0},
        {"half_dwaa.exr", 16, 16, 3, parvo::DataType::half, "dwaa", 0},
        {"float_pxr24.exr", 5, 4, 1, parvo::DataType::float32, "pxr24", 0},
        {"rgb.hdr", 6, 4, 3, parvo::DataType::float32, "", 0},
    };
    for (const auto& s : seeds) {
        parvo::WriteOptions wo;
        wo.compression = s.compression;
        wo.tile_width = s.tile;
        parvo::write_image(dir + "/" + s.name, image(s.w, s.h, s.c, s.type), wo);
    }
    return 0;
}
