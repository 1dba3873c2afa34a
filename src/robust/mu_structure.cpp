// mu.hpp: block structures of Δ (dimension, real/complex blocks, validation).
#include "robust/mu.hpp"

#include <algorithm>

#include "robust/mu_detail.hpp"

namespace dobshape {

using namespace mu_detail;

Index BlockStructure::dim() const {
    Index n = 0;
    for (const Block& b : blocks) n += b.size;
    return n;
}
bool BlockStructure::has_real() const {
    return std::any_of(blocks.begin(), blocks.end(), [](const Block& b) { return b.type == BlockType::RealScalar; });
}
bool BlockStructure::has_complex() const {
    return std::any_of(blocks.begin(), blocks.end(), [](const Block& b) { return b.type != BlockType::RealScalar; });
}
BlockStructure BlockStructure::complexified() const {
    BlockStructure c = *this;
    for (Block& b : c.blocks)
        if (b.type == BlockType::RealScalar) b.type = BlockType::ComplexScalar;
    return c;
}
void BlockStructure::validate() const {
    if (blocks.empty()) throw InvalidArgument("BlockStructure: no blocks");
    for (const Block& b : blocks)
        if (b.size < 1) throw InvalidArgument("BlockStructure: block size must be >= 1");
}

}  // namespace dobshape
