// The README's library example: a torus of 64 x 32 quads to a chain of four levels of detail.
#include <qlod/qlod.h>

#include <cmath>
#include <cstdio>

int main() {
    const unsigned n = 64, m = 32;
    qlod::LodMesh torus;
    for (unsigned i = 0; i < n; ++i)
        for (unsigned j = 0; j < m; ++j) {
            const float u = 6.2831853f * i / n, v = 6.2831853f * j / m;
            torus.positions.insert(torus.positions.end(),
                                   {(2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v)});
            const unsigned i1 = (i + 1) % n, j1 = (j + 1) % m;
            torus.indices.insert(torus.indices.end(), {i * m + j, i1 * m + j, i1 * m + j1, i * m + j1});
        }

    qlod::LodSettings settings;
    settings.levels = 3;  // 2048 quads, then about 512, 128, 32
    const qlod::LodResult result = qlod::build_lods(torus, settings);
    if (!result.ok) {
        std::fprintf(stderr, "qlod: %s\n", result.error.c_str());
        return 1;
    }
    for (const qlod::ChainLevel& level : result.levels) {
        const qlod::LodLevelStats& s = level.stats;
        std::printf("level %u: %u quads, %.1f %% ideal, worst valence %u, Hausdorff %.4f of the diagonal\n", s.level,
                    s.quads, s.ideal_pct, s.worst_valence, s.hausdorff_rel);
    }
    std::printf("qlod %s\n", qlod::version());
    return 0;
}
