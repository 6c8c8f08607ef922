// Runs one denoiser of GuidedDenoising (Zhang et al.'s reference code,
// unmodified, default parameters) on an OBJ and prints the time of its
// denoise() alone, then writes the result. Part of bench/gmnf.sh.
//   driver guided|bilateral IN.obj OUT.obj
#include <chrono>
#include <cstdio>
#include <cstring>
#include "datamanager.h"
#include "parameterset.h"
#include "Algorithms/BilateralNormalFilteringForMeshDenoising.h"
#include "Algorithms/GuidedMeshNormalFiltering.h"

int main(int argc, char **argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: driver guided|bilateral IN.obj OUT.obj\n");
        return 2;
    }
    DataManager data;
    if (!data.ImportMeshFromFile(argv[2])) {
        std::fprintf(stderr, "cannot read %s\n", argv[2]);
        return 1;
    }
    ParameterSet parameters;
    MeshDenoisingBase *method = nullptr;
    if (std::strcmp(argv[1], "guided") == 0)
        method = new GuidedMeshNormalFiltering(&data, &parameters);
    else
        method = new BilateralNormalFilteringForMeshDenoising(&data, &parameters);
    auto start = std::chrono::steady_clock::now();
    method->denoise();
    auto seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("denoise_s %.4f\n", seconds);
    data.MeshToDenoisedMesh();
    if (!data.ExportMeshToFile(argv[3])) {
        std::fprintf(stderr, "cannot write %s\n", argv[3]);
        return 1;
    }
    return 0;
}
