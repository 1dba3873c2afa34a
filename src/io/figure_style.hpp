#pragma once
/// \file figure_style.hpp
/// \brief The figure style of the repository (figures/style.gp), compiled into the library so
///        that `dobshape report` draws its figures in the style of the paper figures without
///        needing the repository at run time: one style file for both.

namespace dobshape::io {

/// The text of figures/style.gp as it was when the library was configured (CMake reads it into
/// a generated source; editing style.gp reconfigures). A script that loads it sets `data_dir`
/// and `out_file` first; the terminal follows the extension of `out_file` (.pdf: pdfcairo,
/// anything else: pngcairo).
const char* figure_style_gp();

}  // namespace dobshape::io
