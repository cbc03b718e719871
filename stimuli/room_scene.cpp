// builtin:room — a dim interior with a bright window, the default scene.
//
// Levels are nominal luminances (cd/m²) of a room lit only by daylight from
// its window and one lamp: walls and furniture 0.01-10, a sun patch on the
// floor ~500, the outside view 10^2-1.6·10^4 (sunlit facade, foliage, sky with
// clouds) and a lamp bulb rim ~2.5·10^4.  Most of the area is dim and a
// sizable region (the window, ~13 % of the frame) is 10^2-10^4 times brighter,
// which is exactly where global and local adaptation disagree.
//
// Geometry lives in normalised coordinates (u, v) = pixel centre / size, and
// texture frequencies are in cycles per image height with the octave count
// capped at the pixel Nyquist limit: every resolution shows the same room,
// with finer texture at higher resolutions.  Textures are multiplicative
// exp(σ·noise) so every value stays strictly positive.
#include <algorithm>
#include <cmath>
#include <vector>

#include "stimuli/builtin_scenes.hpp"
#include "stimuli/noise.hpp"

namespace sehdr::stimuli {

namespace {

// One noise layer per material so textures are independent.
enum Layer : std::uint64_t {
    L_PLASTER = 1,
    L_PLANK,
    L_GRAIN,
    L_CLOUD,
    L_BRICK,
    L_BRICK_FINE,
    L_FACADE_WIN,
    L_TREE_SHAPE,
    L_LEAVES,
    L_BARK,
    L_PAVEMENT,
    L_FRAME,
    L_CURTAIN,
    L_SHELF_WOOD,
    L_SHELF_BACK,
    L_BOOKS,
    L_BOOK_TEX,
    L_FABRIC,
    L_PAINTING,
    L_SHADE,
    L_UNDER
};

inline double frac(double x) { return x - std::floor(x); }
inline double clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }
inline double smoothstep(double a, double b, double x)
{
    const double t = clamp01((x - a) / (b - a));
    return t * t * (3.0 - 2.0 * t);
}
inline bool inside(const NormRect& r, double u, double v) { return u >= r.u0 && u < r.u1 && v >= r.v0 && v < r.v1; }

struct Book {
    double u0, u1, top;  // spine extent in u, top edge in v
    double level;        // cd/m²
};

constexpr double kFloorV = 0.70;
constexpr NormRect kShelf{0.04, 0.14, 0.27, 0.86};
constexpr double kShelfBoards[] = {0.14, 0.30, 0.46, 0.62, 0.78};
constexpr double kBoardThick = 0.018, kSidePanel = 0.012;
constexpr NormRect kPicture{0.31, 0.19, 0.45, 0.38};
constexpr NormRect kCurtain{0.50, 0.06, 0.575, 0.67};
constexpr NormRect kSofa{0.30, 0.56, 0.54, 0.89};
constexpr double kLampU = 0.925;

class Room {
public:
    Room(int w, int h, std::uint64_t seed) : W_(w), H_(h), seed_(seed), aspect_(double(w) / h)
    {
        // Books: a deterministic 1-D partition of each compartment.
        for (int c = 0; c < 4; ++c) {
            const double top = kShelfBoards[c] + kBoardThick, bottom = kShelfBoards[c + 1];
            double u = kShelf.u0 + kSidePanel;
            int k = 0;
            while (true) {
                const double wdt = 0.005 + 0.014 * noise::uniform(seed_, L_BOOKS, c, 4 * k);
                if (u + wdt > kShelf.u1 - kSidePanel) break;
                const double hfrac = 0.55 + 0.4 * noise::uniform(seed_, L_BOOKS, c, 4 * k + 1);
                const double r = noise::uniform(seed_, L_BOOKS, c, 4 * k + 2);
                // Occasionally a gap, else a spine with a wide spread of tones.
                if (noise::uniform(seed_, L_BOOKS, c, 4 * k + 3) > 0.12)
                    books_[c].push_back({u, u + wdt, bottom - hfrac * (bottom - top), 0.12 + 2.4 * r * r});
                u += wdt + 0.0015;
                ++k;
            }
        }
    }

    double operator()(int x, int y) const
    {
        const double u = (x + 0.5) / W_, v = (y + 0.5) / H_;
        double L = background(u, v);
        if (inside(kPicture, u, v)) L = picture(u, v);
        if (inside(kRoomWindow, u, v)) L = window(u, v);
        if (inside(kCurtain, u, v)) L = curtain(u, v);
        if (inside(kShelf, u, v)) L = shelf(u, v);
        if (inside(kSofa, u, v)) L = sofa(u, v, L);
        L = lamp(u, v, L);
        return L;
    }

private:
    // fbm at `freq` cycles per image height, isotropic in the image plane.
    double tex(std::uint64_t layer, double u, double v, double freq, int max_oct = 6) const
    {
        return noise::fbm(seed_, layer, u * aspect_ * freq, v * freq, noise::octaves_for(freq / H_, max_oct));
    }
    // Anisotropic variant: separate frequencies along u and v.
    double tex2(std::uint64_t layer, double u, double v, double fu, double fv, int max_oct = 5) const
    {
        return noise::fbm(seed_, layer, u * aspect_ * fu, v * fv, noise::octaves_for(std::max(fu, fv) / H_, max_oct));
    }
    double d2(double u, double v, double uc, double vc) const
    {
        const double du = (u - uc) * aspect_, dv = v - vc;
        return du * du + dv * dv;
    }

    double background(double u, double v) const
    {
        if (v < kFloorV) {
            if (v < 0.05) return 0.8 * std::exp(0.1 * tex(L_PLASTER, u, v, 20));           // ceiling band
            if (v > kFloorV - 0.015) return 1.5 * std::exp(0.1 * tex(L_FRAME, u, v, 30));  // skirting
            double light = 0.5 + 0.5 * v / kFloorV;
            light += 2.5 * std::exp(-d2(u, v, 0.71, 0.6) / 0.05);     // daylight spill around the window
            light += 4.0 * std::exp(-d2(u, v, kLampU, 0.28) / 0.01);  // lamp pool
            light *= 0.55 + 0.45 * smoothstep(0.0, 0.1, u);           // dark left corner
            return 3.0 * light * std::exp(0.12 * tex(L_PLASTER, u, v, 12));
        }
        return floor_boards(u, v);
    }

    double floor_boards(double u, double v) const
    {
        constexpr double plank_w = 0.07;
        const double p = std::floor(u / plank_w);
        const double tone = 0.6 + 0.8 * noise::uniform(seed_, L_PLANK, static_cast<std::int64_t>(p));
        const double grain = std::exp(0.25 * tex2(L_GRAIN, u + 0.37 * p, v, 60, 6));
        const double gap = frac(u / plank_w) < 0.04 ? 0.35 : 1.0;
        double light = 0.6 + 0.8 * (v - kFloorV) / (1.0 - kFloorV);
        light += 2.0 * std::exp(-d2(u, v, 0.70, 0.78) / 0.05) + 1.5 * std::exp(-d2(u, v, kLampU, 0.85) / 0.005);
        double L = 2.0 * light * tone * grain * gap;
        // Sun patch: the window projected onto the floor, with the mullion shadows.
        if (v >= 0.76 && v < 0.97) {
            const double shift = -0.6 * (v - 0.76);
            const double pu = (u - (0.50 + shift)) / 0.30, pv = (v - 0.76) / 0.21;
            if (pu >= 0.0 && pu < 1.0) {
                const bool mullion = std::fabs(pu - 0.5) < 0.025 || std::fabs(pv - 0.49) < 0.025;
                L = 500.0 * tone * grain * gap * (mullion ? 0.012 : 1.0);
            }
        }
        return L;
    }

    double picture(double u, double v) const
    {
        const double b = 0.008;
        if (u < kPicture.u0 + b || u >= kPicture.u1 - b || v < kPicture.v0 + b * aspect_ ||
            v >= kPicture.v1 - b * aspect_)
            return 0.4 * std::exp(0.1 * tex(L_FRAME, u, v, 40));
        return 1.5 * std::exp(0.9 * tex(L_PAINTING, u, v, 25));
    }

    double window(double u, double v) const
    {
        const double wu = (u - kRoomWindow.u0) / (kRoomWindow.u1 - kRoomWindow.u0);
        const double wv = (v - kRoomWindow.v0) / (kRoomWindow.v1 - kRoomWindow.v0);
        // Frame and mullions: backlit painted wood, the darkest thing next to the brightest.
        const double fb = 0.035;
        if (wu < fb || wu > 1.0 - fb || wv < fb || wv > 1.0 - fb || std::fabs(wu - 0.5) < 0.02 ||
            std::fabs(wv - 0.49) < 0.02)
            return 2.5 * std::exp(0.1 * tex(L_FRAME, u, v, 40));
        return 0.85 * outside(wu, wv);  // glass transmission
    }

    double outside(double wu, double wv) const
    {
        double L;
        const double roof = wu < 0.3 ? 0.30 : 0.38;
        if (wu < 0.64 && wv > roof) {
            L = facade(wu, wv, roof);
        } else if (wv > 0.88) {
            L = 2500.0 * std::exp(0.2 * tex(L_PAVEMENT, wu, wv, 30));
        } else {
            const double cloud = tex(L_CLOUD, wu * 0.5, wv * 0.6, 8);
            L = 4500.0 * (0.75 + 0.5 * wv) * (1.0 + 2.5 * std::max(0.0, cloud));
        }
        // Tree in front of the right half: sunlit and shaded leaves, dark trunk.
        const double shape = 1.0 + 0.25 * tex(L_TREE_SHAPE, wu, wv, 4);
        const double dr = std::hypot((wu - 0.83) * 1.3, wv - 0.52) / (0.3 * shape);
        if (dr < 1.0)
            L = 900.0 * (0.6 + 0.6 * (1.0 - wv)) * std::exp(0.8 * tex(L_LEAVES, wu, wv, 60));
        else if (wu > 0.81 && wu < 0.85 && wv > 0.75)
            L = 250.0 * std::exp(0.3 * tex2(L_BARK, wu, wv, 80, 10));
        return L;
    }

    double facade(double wu, double wv, double roof) const
    {
        if (wv < roof + 0.03) return 1000.0 * std::exp(0.2 * tex(L_BRICK_FINE, wu, wv, 60));  // eave shadow
        // Facade windows: dark openings with random reflections.
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 2; ++r) {
                const double cu = 0.08 + 0.2 * c, cv = 0.45 + 0.2 * r;
                if (wu >= cu && wu < cu + 0.1 && wv >= cv && wv < cv + 0.12)
                    return 60.0 * (1.0 + 3.0 * noise::uniform(seed_, L_FACADE_WIN, c, r)) *
                           std::exp(0.3 * tex(L_FACADE_WIN, wu, wv, 40));
            }
        constexpr double bh = 0.03, bw = 0.06;
        const double row = std::floor(wv / bh);
        const double bu = wu / bw + 0.5 * std::fmod(row, 2.0);
        const double col = std::floor(bu);
        const bool mortar = frac(wv / bh) < 0.15 || frac(bu) < 0.08;
        const double tone =
            0.8 + 0.4 * noise::uniform(seed_, L_BRICK, static_cast<std::int64_t>(col), static_cast<std::int64_t>(row));
        return 3500.0 * (mortar ? 0.75 : tone) * std::exp(0.1 * tex(L_BRICK_FINE, wu, wv, 80));
    }

    double curtain(double u, double v) const
    {
        const double wobble = 0.5 * tex(L_CURTAIN, u, v, 3);
        const double fold = 0.5 + 0.5 * std::sin(2.0 * M_PI * (u - kCurtain.u0) / 0.012 + wobble);
        const double lit = 8.0 + 30.0 * smoothstep(0.53, 0.575, u);  // translucent where the window backs it
        return lit * (0.35 + 0.65 * fold) * std::exp(0.1 * tex(L_CURTAIN, u, v, 80));
    }

    double shelf(double u, double v) const
    {
        const double side_light = 0.7 + 0.6 * (u - kShelf.u0) / (kShelf.u1 - kShelf.u0);
        const double wood = 0.9 * side_light * std::exp(0.2 * tex2(L_SHELF_WOOD, u, v, 10, 80));
        if (u < kShelf.u0 + kSidePanel || u >= kShelf.u1 - kSidePanel) return wood;
        int c = -1;
        for (int i = 0; i < 5; ++i) {
            if (v >= kShelfBoards[i] && v < kShelfBoards[i] + kBoardThick) return wood;
            if (i < 4 && v >= kShelfBoards[i] + kBoardThick && v < kShelfBoards[i + 1]) c = i;
        }
        if (c < 0) return wood;  // plinth below the last board
        const double top = kShelfBoards[c] + kBoardThick, bottom = kShelfBoards[c + 1];
        // The board above shadows the top of each compartment.
        const double shade = 0.5 + 0.5 * (v - top) / (bottom - top);
        for (const Book& b : books_[c])
            if (u >= b.u0 && u < b.u1 && v >= b.top)
                return b.level * side_light * shade * std::exp(0.08 * tex(L_BOOK_TEX, u, v, 120));
        return 0.06 * std::exp(0.3 * tex(L_SHELF_BACK, u, v, 30));  // deep shadow behind the books
    }

    double sofa(double u, double v, double under) const
    {
        const double lit = 0.6 + 0.8 * (u - kSofa.u0) / (kSofa.u1 - kSofa.u0);
        const double fabric = std::exp(0.15 * tex(L_FABRIC, u, v, 150));
        const bool arm = u < 0.33 || u >= 0.51;
        if (v >= 0.86) {  // under the sofa: the darkest spot of the room, legs at the corners
            const bool leg = (u < 0.315 || u >= 0.525) && v < 0.885;
            return (leg ? 0.2 : 0.012) * std::exp(0.3 * tex(L_UNDER, u, v, 40));
        }
        if (arm && v >= 0.62) return 0.9 * lit * fabric;
        if (v < 0.62) return arm ? under : 0.7 * lit * (1.0 + 0.4 * (0.62 - v) / 0.06) * fabric;
        if (v < 0.69) return 0.7 * lit * fabric;                                              // backrest
        if (v < 0.76) return (std::fabs(u - 0.42) < 0.003 ? 0.3 : 1.0) * 1.1 * lit * fabric;  // seat cushions
        return 0.5 * lit * fabric;                                                            // front panel
    }

    double lamp(double u, double v, double L) const
    {
        const double du = std::fabs(u - kLampU);
        if (v >= 0.21 && v < 0.33) {
            const double half = 0.025 + 0.015 * (v - 0.21) / 0.12;
            if (du < half) return 900.0 * (0.6 + 0.8 * (v - 0.21) / 0.12) * std::exp(0.1 * tex(L_SHADE, u, v, 80));
        }
        if (v >= 0.33 && v < 0.34 && du < 0.03) return 2.5e4;  // bulb seen under the shade rim
        if (v >= 0.34 && v < 0.84 && du < 0.003) return 0.5;   // pole
        if (v >= 0.84 && v < 0.855 && du < 0.03) return 0.4;   // base
        return L;
    }

    int W_, H_;
    std::uint64_t seed_;
    double aspect_;
    std::vector<Book> books_[4];
};

}  // namespace

cv::Mat_<double> room_scene(int width, int height, std::uint64_t seed)
{
    const Room room(width, height, seed);
    cv::Mat_<double> out(height, width);
    // Each pixel is a pure function of its coordinates: any split is deterministic.
    cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            double* row = out[y];
            for (int x = 0; x < width; ++x) row[x] = room(x, y);
        }
    });
    return out;
}

}  // namespace sehdr::stimuli
