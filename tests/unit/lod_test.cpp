#include <parvo/lod.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace parvo;

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
}  // namespace

TEST_CASE("the three LOD formulas on known footprints", "[lod]") {
    // 256² texture; x step covers 3 texels in u and 4 in v, y step 1 texel in u.
    const Derivs d{3.f / 256, 4.f / 256, 1.f / 256, 0.f};
    // du = max(3, 1) = 3, dv = max(4, 0) = 4.
    CHECK(footprint_texels(d, 256, 256, LodFormula::euclidean) == Approx(5.0));
    CHECK(footprint_texels(d, 256, 256, LodFormula::max) == Approx(4.0));
    CHECK(footprint_texels(d, 256, 256, LodFormula::footprint) == Approx(5.0));  // |(3,4)| vs |(1,0)|
    const LodOptions o;
    CHECK(select_lod(4.f, 8, o) == Approx(2.0));
    CHECK(select_lod(5.f, 8, o) == Approx(std::log2(5.0)));

    // A diagonal footprint: euclidean is sqrt(2) larger than max, footprint uses the true length.
    const Derivs diag{2.f / 64, 2.f / 64, -2.f / 64, 2.f / 64};
    CHECK(footprint_texels(diag, 64, 64, LodFormula::max) == Approx(2.0));
    CHECK(footprint_texels(diag, 64, 64, LodFormula::euclidean) == Approx(2.0 * std::sqrt(2.0)));
    CHECK(footprint_texels(diag, 64, 64, LodFormula::footprint) == Approx(2.0 * std::sqrt(2.0)));

    // Non-square textures measure u in width texels and v in height texels.
    const Derivs v_only{0, 1.f / 16, 0, 0};
    CHECK(footprint_texels(v_only, 1024, 16, LodFormula::max) == Approx(1.0));
}

TEST_CASE("LOD bias and clamps", "[lod]") {
    LodOptions o;
    o.bias = 0.5f;
    CHECK(select_lod(4.f, 8, o) == Approx(2.5));
    o.bias = -3.f;
    CHECK(select_lod(4.f, 8, o) == 0.f);  // clamped at the finest level
    o = {};
    o.min_lod = 1.f;
    o.max_lod = 3.f;
    CHECK(select_lod(1.f, 8, o) == 1.f);
    CHECK(select_lod(1e6f, 8, o) == 3.f);
    CHECK(select_lod(1e6f, 2, LodOptions{}) == 2.f);  // beyond the coarsest level
    o.min_lod = 5.f;                                   // min above max: min wins, no NaN
    CHECK(select_lod(4.f, 8, o) == 5.f);
}

TEST_CASE("degenerate derivatives never give NaN", "[lod]") {
    const LodOptions o;
    for (LodFormula f : {LodFormula::footprint, LodFormula::euclidean, LodFormula::max}) {
        CAPTURE(to_string(f));
        CHECK(select_lod(footprint_texels(Derivs{}, 512, 512, f), 9, o) == 0.f);  // magnification
        CHECK(select_lod(footprint_texels(Derivs{kInf, 0, 0, 0}, 512, 512, f), 9, o) == 9.f);
        CHECK(select_lod(footprint_texels(Derivs{0, kNaN, 0, 0}, 512, 512, f), 9, o) == 9.f);
        CHECK(select_lod(footprint_texels(Derivs{0, 0, -kInf, kNaN}, 512, 512, f), 9, o) == 9.f);
        CHECK(select_lod(footprint_texels(Derivs{1e30f, 1e30f, 0, 0}, 512, 512, f), 9, o) == 9.f);
    }
    CHECK(select_lod(kNaN, 4, o) == 4.f);
    const RipLod r = select_rip_lod(Derivs{kNaN, 0, 0, 0}, 64, 64, 6, 6, o);
    CHECK(r.u == 6.f);
    CHECK(r.v == 6.f);
    const AnisoFootprint a = aniso_footprint(Derivs{0, kInf, 0, 0}, 64, 64, 6, 16, o);
    CHECK(a.probes == 1);
    CHECK(a.lod == 6.f);
    const AnisoFootprint z = aniso_footprint(Derivs{}, 64, 64, 6, 16, o);
    CHECK(z.probes == 1);
    CHECK(z.lod == 0.f);
}

TEST_CASE("RIP levels follow each texture axis separately", "[lod]") {
    const RipLod r = select_rip_lod(Derivs{8.f / 256, 0, 0, 1.f / 256}, 256, 256, 8, 8, LodOptions{});
    CHECK(r.u == Approx(3.0));
    CHECK(r.v == Approx(0.0));
}

TEST_CASE("anisotropic probes split the major axis", "[lod]") {
    // x footprint 16 texels along u, y footprint 2 texels along v: 8 probes at level 1.
    const Derivs d{16.f / 256, 0, 0, 2.f / 256};
    const AnisoFootprint a = aniso_footprint(d, 256, 256, 8, 16, LodOptions{});
    CHECK(a.probes == 8);
    CHECK(a.lod == Approx(1.0));
    CHECK(a.du == d.dudx);
    CHECK(a.dv == 0.f);
    // 1:1000 is capped at max_aniso; the level then follows major / max_aniso.
    const Derivs e{1000.f / 4096, 0, 0, 1.f / 4096};
    const AnisoFootprint b = aniso_footprint(e, 4096, 4096, 12, 16, LodOptions{});
    CHECK(b.probes == 16);
    CHECK(b.lod == Approx(std::log2(1000.0 / 16)));
    // A zero minor axis (a line footprint) takes max_aniso probes, not infinitely many.
    const AnisoFootprint c = aniso_footprint(Derivs{4.f / 64, 0, 0, 0}, 64, 64, 6, 8, LodOptions{});
    CHECK(c.probes == 8);
}
