#include "stimuli/scene_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "config/param_registry.hpp"
#include "stimuli/image_header.hpp"

#include <cstdio>
#include <cstdlib>
#include <unistd.h>

namespace sehdr::stimuli {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& why)
{
    throw config::ConfigError(fmt::format("{}: {}", what, why));
}

const char* depth_name(int depth)
{
    switch (depth) {
    case CV_8U: return "8-bit unsigned";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit signed integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    case CV_16F: return "16-bit float";
    default: return "unknown depth";
    }
}

}  // namespace

cv::Mat_<double> luminance_from_image(const cv::Mat& img, const std::string& what)
{
    if (img.empty() || img.rows < 1 || img.cols < 1) fail(what, fmt::format("empty image ({}x{})", img.cols, img.rows));
    const int depth = img.depth(), ch = img.channels();
    if (depth == CV_8U || depth == CV_8S)
        fail(what, fmt::format("{} image: 8-bit files are display-encoded (gamma), not linear light; "
                               "use Radiance .hdr, OpenEXR, 16-bit linear PNG/TIFF or float TIFF",
                               depth_name(depth)));
    if (depth != CV_16U && depth != CV_16F && depth != CV_32F && depth != CV_64F)
        fail(what, fmt::format("unsupported sample type {} (need 16-bit unsigned, or 16/32/64-bit float)",
                               depth_name(depth)));
    if (ch != 1 && ch != 3)
        fail(what, fmt::format("{} channels unsupported (need 1 = mono or 3 = colour{})", ch,
                               ch == 4 ? "; remove the alpha channel" : ""));

    cv::Mat d;
    img.convertTo(d, CV_MAKETYPE(CV_64F, ch));

    // One pass: count every bad sample, remember the first in raster order.
    std::size_t n_nonfinite = 0, n_negative = 0;
    int fx = -1, fy = -1, fc = -1;
    double fv = 0.0;
    for (int y = 0; y < d.rows; ++y) {
        const double* row = d.ptr<double>(y);
        for (int x = 0; x < d.cols; ++x)
            for (int c = 0; c < ch; ++c) {
                const double v = row[x * ch + c];
                const bool nonfinite = !std::isfinite(v);
                if (nonfinite)
                    ++n_nonfinite;
                else if (v < 0.0)
                    ++n_negative;
                else
                    continue;
                if (fx < 0) fx = x, fy = y, fc = c, fv = v;
            }
    }
    if (n_nonfinite + n_negative > 0) {
        // Report colour channels by name: OpenCV order is B, G, R.
        const std::string chan = ch == 1 ? "" : fmt::format(", channel {}", "BGR"[fc]);
        fail(what, fmt::format("{} non-finite (NaN/Inf) and {} negative samples of {}; first at x={}, y={}{} "
                               "(value {})",
                               n_nonfinite, n_negative, d.total() * ch, fx, fy, chan, fv));
    }

    cv::Mat_<double> out(d.rows, d.cols);
    if (ch == 1) {
        d.copyTo(out);
    } else {
        for (int y = 0; y < d.rows; ++y) {
            const double* row = d.ptr<double>(y);
            double* o = out[y];
            for (int x = 0; x < d.cols; ++x)
                o[x] = kLumaB * row[3 * x] + kLumaG * row[3 * x + 1] + kLumaR * row[3 * x + 2];
        }
    }
    return out;
}

cv::Mat_<double> load_scene_file(const std::string& path, const std::string& key)
{
    const std::string what = fmt::format("{} = '{}'", key, path);
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) fail(what, "file does not exist");
    if (!fs::is_regular_file(path, ec)) fail(what, "not a regular file");
    if (!std::ifstream(path, std::ios::binary).good()) fail(what, "file cannot be opened for reading");
    if (fs::file_size(path, ec) == 0) fail(what, "file is empty (0 bytes)");
    // Refuse a huge declared size before the decoder allocates it.
    const auto dims = read_image_dims(path);
    if (dims) {
        if (dims->width < 1 || dims->height < 1)
            fail(what, fmt::format("{} header declares a {}x{} image", dims->format, dims->width, dims->height));
        if (dims->width > max_scene_pixels / dims->height)  // w·h > limit, without overflowing w·h
            fail(what, fmt::format("{} header declares {}x{} = {:.4g} pixels, above the limit of {} pixels for a scene",
                                   dims->format, dims->width, dims->height, double(dims->width) * double(dims->height),
                                   max_scene_pixels));
    }
    // OpenCV prints its decoder complaints on stderr itself: catch them, so the
    // user gets one message (with the decoder's reason folded in).
    cv::Mat img;
    std::string decoder_says;
    {
        std::fflush(stderr);
        FILE* capture = std::tmpfile();
        const int saved = capture ? ::dup(2) : -1;
        if (saved >= 0) ::dup2(fileno(capture), 2);
        std::string thrown;
        try {
            img = cv::imread(path, cv::IMREAD_UNCHANGED);
        } catch (const cv::Exception& e) {
            thrown = e.what();
        }
        if (saved >= 0) {
            std::fflush(stderr);
            ::dup2(saved, 2);
            ::close(saved);
            std::rewind(capture);
            char buf[512];
            while (std::fgets(buf, sizeof buf, capture)) decoder_says += buf;
        }
        if (capture) std::fclose(capture);
        if (!thrown.empty()) decoder_says += thrown;
        for (char& ch : decoder_says)
            if (ch == '\n' || ch == '\r') ch = ' ';
        while (!decoder_says.empty() && decoder_says.back() == ' ') decoder_says.pop_back();
        if (decoder_says.size() > 200) decoder_says = decoder_says.substr(0, 200) + "...";
    }
    if (img.empty() && decoder_says.find("CV_IO_MAX_IMAGE_PIXELS") != std::string::npos) {
        // sehdr sets OpenCV's limit to the scene limit (models/app/main.cpp).
        const char* lim = std::getenv("OPENCV_IO_MAX_IMAGE_PIXELS");
        fail(what, fmt::format("the file's header declares more pixels than the limit of {} pixels for a scene",
                               lim ? lim : "OpenCV's"));
    }
    if (img.empty())
        fail(what, std::string("cannot decode image (unsupported format, or truncated/corrupt file)") +
                       (decoder_says.empty() ? "" : "; decoder: " + decoder_says));
    // The decoder may have expanded the file's channels (grey + alpha PNG -> 4):
    // name the count the file declares, not the decoded one.
    if (dims && dims->channels > 0 && dims->channels != 1 && dims->channels != 3 && img.channels() != 1 &&
        img.channels() != 3 &&
        (img.depth() == CV_16U || img.depth() == CV_16F || img.depth() == CV_32F || img.depth() == CV_64F)) {
        const bool alpha = dims->channel_names.find("alpha") != std::string::npos ||
                           dims->channel_names.find(", A") != std::string::npos ||
                           dims->channel_names.find("extra") != std::string::npos;
        fail(what, fmt::format("{} file with {} channel{} ({}) unsupported (need 1 = mono or 3 = colour{})",
                               dims->format, dims->channels, dims->channels == 1 ? "" : "s", dims->channel_names,
                               alpha ? "; remove the alpha channel" : ""));
    }
    return luminance_from_image(img, what);
}

}  // namespace sehdr::stimuli
