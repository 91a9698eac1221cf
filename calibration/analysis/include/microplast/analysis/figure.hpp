#pragma once
// PNG figures through gnuplot: microplast::render_png with a fix for gnuplot
// 5.4 (see src/figure.cpp). Same arguments and behaviour.
#include <filesystem>
#include <string>

#include "microplast/support/plot.hpp"

namespace microplast::analysis {

bool render_figure(const microplast::Figure& figure, const std::filesystem::path& png,
                   std::string* message = nullptr);

}  // namespace microplast::analysis
