#pragma once
/// \file design_report.hpp
/// \brief `dobshape report`: the design result plus data files, figures and a Markdown report.
///
/// Writes into DIR (created): result.json (as `dobshape design`), loop_shapes.dat (σ̄/σ_ min of
/// G, G_s = W2 G W1 and of the loop G K, columns: ω, G, Gs, GK), controller.dat (σ of K and
/// K∞), sensitivity.dat (σ̄ of S = (I − G K)⁻¹ and T = I − S), q.dat (|Q|, phase, SISO only),
/// step_disturbance.dat (y after a unit output step disturbance, needs sample_rate_hz:
/// the closed loop S is discretized by ZOH at the spec's rate), for SISO specs the classical DOB
/// baseline beside the loop-shaping Q: baseline.dat (|1 − Q|, |Q| of both) and, with a sample
/// rate, baseline_step.dat (both DOB loops alone after the same unit output step disturbance),
/// report.md and, if gnuplot is
/// on PATH, PNG figures.
///
/// Nothing is written when the design fails. The files are written into a fresh private folder
/// beside DIR (same parent, `.DIR.tmpXXXXXX`, mkdtemp); at the end it is renamed to DIR in one
/// step, or, when DIR already exists, its files are renamed into DIR one by one (each atomic).
/// Any failure before that removes the staging folder and the parent folders this run created,
/// so a failed run leaves nothing behind.
/// Cost: one design, a few hundred frequency points per curve.
#include <ostream>
#include <string>
#include <vector>

#include "io/spec.hpp"

namespace dobshape::io {

/// Every file name the report may write into DIR (to refuse a DIR that holds the spec under
/// one of them).
const std::vector<std::string>& report_file_names();

/// Runs the design and writes the report into out_dir; progress lines go to `progress`.
/// \throws InvalidArgument / NumericalFailure as run_design(); IoError on I/O failure.
void write_design_report(const DesignSpec& spec, const std::string& spec_path, const std::string& out_dir,
                         std::ostream& progress);

}  // namespace dobshape::io
