// SPDX-License-Identifier: MIT
// See logging.h. The JSON sink formats each record itself with nlohmann::json, so messages with quotes,
// backslashes or control characters stay valid JSON.
#include "logging.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>

#include <nlohmann/json.hpp>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace qlod::cli {
namespace {

LogSettings g_settings;

class JsonLineSink : public spdlog::sinks::base_sink<std::mutex> {
protected:
    void sink_it_(const spdlog::details::log_msg& msg) override {
        using namespace std::chrono;
        const auto t = msg.time;
        const std::time_t secs = system_clock::to_time_t(t);
        const long ms = long(duration_cast<milliseconds>(t.time_since_epoch()).count() % 1000);
        std::tm tm{};
        gmtime_r(&secs, &tm);
        char stamp[40];
        const size_t n = std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &tm);
        std::snprintf(stamp + n, sizeof stamp - n, ".%03ldZ", ms);
        const spdlog::string_view_t level = spdlog::level::to_string_view(msg.level);
        nlohmann::json j = {{"time", stamp},
                            {"level", std::string(level.data(), level.size())},
                            {"msg", std::string(msg.payload.data(), msg.payload.size())}};
        const std::string line = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
        std::fwrite(line.data(), 1, line.size(), stderr);
    }
    void flush_() override { std::fflush(stderr); }
};

}  // namespace

void configure_logging(const LogSettings& s) {
    g_settings = s;
    std::shared_ptr<spdlog::logger> logger;
    if (s.format == LogFormat::json) {
        logger = std::make_shared<spdlog::logger>("qlod", std::make_shared<JsonLineSink>());
    } else {
        logger = std::make_shared<spdlog::logger>("qlod", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
        logger->set_pattern("qlod: %^%l%$: %v");
    }
    logger->set_level(s.quiet ? spdlog::level::err : s.verbose ? spdlog::level::debug : spdlog::level::info);
    logger->flush_on(spdlog::level::info);
    spdlog::set_default_logger(logger);
}

const LogSettings& log_settings() { return g_settings; }

Status parse_log_format(const std::string& text, LogFormat& out) {
    if (text == "text") out = LogFormat::text;
    else if (text == "json") out = LogFormat::json;
    else return Status::error(ErrorKind::usage, "--log-format must be text or json, not '" + text + "'");
    return Status::ok();
}

}  // namespace qlod::cli
