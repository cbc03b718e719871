#include "pixel/architecture_factory.hpp"

#include "pixel/shared_va_pixel.hpp"

namespace sehdr::pixel {

std::shared_ptr<const PixelArchitecture> make_architecture(int va_share, int width, int height)
{
    if (va_share <= 1) return std::make_shared<PaperPixel>(width, height);
    return std::make_shared<SharedVaPixel>(width, height, va_share);
}

}  // namespace sehdr::pixel
