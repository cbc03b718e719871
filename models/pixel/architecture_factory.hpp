// The one factory of pixel architectures (registration: pixel.va_share).
#pragma once

#include "pixel/pixel_architecture.hpp"

#include <memory>

namespace sehdr::pixel {

// va_share = 1: the paper's pixel; k > 1: the shared-Va pixel (k x k blocks).
std::shared_ptr<const PixelArchitecture> make_architecture(int va_share, int width, int height);

}  // namespace sehdr::pixel
