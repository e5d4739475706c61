// SPDX-License-Identifier: MIT
// Shared helpers for the tests: where the shared models are, scratch directories, running qlod.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include <catch2/catch.hpp>

namespace qlod::test {

// The shared models folder: $QLOD_MODELS, else ../shared/models beside the checkout.
inline std::string models_dir() {
    if (const char* env = std::getenv("QLOD_MODELS")) return env;
    return QLOD_DEFAULT_MODELS;
}

// Full path of a shared model, or "" (with a printed reason) when the folder or file is absent:
// callers return early, which Catch2 v2 reports as a pass with the warning shown.
inline std::string model(const std::string& rel) {
    std::string p = models_dir() + "/" + rel;
    if (!std::filesystem::exists(p)) {
        WARN("skipped: shared model " << p << " not found (set QLOD_MODELS)");
        return "";
    }
    return p;
}

// A fresh, empty scratch directory under the system temp dir, removed when the object dies.
struct TempDir {
    std::filesystem::path path;
    explicit TempDir(const std::string& name) {
        path = std::filesystem::temp_directory_path() /
               ("qlod-test-" + name + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
    static int& counter() {
        static int c = 0;
        return c;
    }
};

// Path of the built qlod binary.
inline std::string qlod_binary() { return QLOD_BINARY; }

}  // namespace qlod::test
