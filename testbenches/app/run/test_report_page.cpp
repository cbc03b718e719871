// The report page renders in a real browser: headless Debian chromium takes a
// screenshot of out/index.html and the picture must show the page's layout
// (its header bar, the key-figure table, the plot images), not an empty page.
#include "app/subprocess.hpp"
#include "cli_support.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

using namespace sehdr::testing;

namespace {
std::string find_chromium()
{
    for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
        if (std::filesystem::exists(c)) return c;
    return "";
}
}  // namespace

TEST_CASE("report page: index.html renders in headless chromium with its header, table and plots",
          "[cli][report][browser]")
{
    const auto chromium = find_chromium();
    if (chromium.empty()) {
        WARN("chromium is not installed (scripts/bootstrap.sh installs it): report page not checked");
        return;
    }
    const auto dir = scratch_dir("report-page");
    const auto out = dir / "out";
    const auto r = run_cli("run --quiet --frames 10 --out " + out.string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    REQUIRE(std::filesystem::exists(out / "index.html"));
    std::ifstream in(out / "index.html");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string page = ss.str();
    for (const char* s : {"plots/frames.png", "plots/convergence.png", "plots/probes.png", "id='key'", "id='frames'"})
        CHECK(page.find(s) != std::string::npos);
    for (const char* img : {"frames.png", "convergence.png", "probes.png"})
        CHECK(std::filesystem::exists(out / "plots" / img));

    const auto profile = dir / "chromium-profile";  // a new, empty profile
    std::filesystem::create_directories(profile);
    const auto shot = dir / "shot.png";
    sehdr::app::SpawnOptions opt;
    opt.stdout_file = opt.stderr_file = dir / "chromium.log";
    opt.timeout = std::chrono::seconds(120);
    const auto res = sehdr::app::run_process(
        {chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--user-data-dir=" + profile.string(), "--window-size=1280,1800", "--screenshot=" + shot.string(),
         "file://" + std::filesystem::absolute(out / "index.html").string()},
        opt);
    REQUIRE(res.ok());
    const cv::Mat img = cv::imread(shot.string(), cv::IMREAD_COLOR);
    REQUIRE(!img.empty());
    CHECK(img.cols == 1280);
    CHECK(img.rows == 1800);
    // Header bar: the page's dark blue (#1f3a5f, BGR 5f 3a 1f) across the top.
    const cv::Vec3b hb = img.at<cv::Vec3b>(10, 640);
    CHECK(std::abs(int(hb[0]) - 0x5f) <= 6);
    CHECK(std::abs(int(hb[1]) - 0x3a) <= 6);
    CHECK(std::abs(int(hb[2]) - 0x1f) <= 6);
    // Below it: white page with the table and the rendered plots.  A page
    // whose images failed would be text on white: few non-white pixels, few colours.
    std::int64_t non_white = 0, dark_rows = 0;
    std::set<int> colours;
    for (int y = 80; y < img.rows; ++y) {
        int row_dark = 0;
        for (int x = 0; x < img.cols; ++x) {
            const auto& p = img.at<cv::Vec3b>(y, x);
            if (p[0] < 235 || p[1] < 235 || p[2] < 235) ++non_white;
            if (p[0] < 40 && p[1] < 40 && p[2] < 40) ++row_dark;
            colours.insert((p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3));
        }
        dark_rows += row_dark > 200;  // the frame images are mostly black (the dark room)
    }
    const double frac = double(non_white) / double(std::int64_t(img.cols) * (img.rows - 80));
    INFO("non-white fraction " << frac << ", colours " << colours.size() << ", dark rows " << dark_rows);
    CHECK(frac > 0.10);
    CHECK(colours.size() > 50);
    CHECK(dark_rows > 150);  // the two frame pictures (about 270 px high each) rendered
}
