#include "eigentrack/firmware/config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "eigentrack/capacity.hpp"
#include "eigentrack/json.hpp"

namespace eigentrack::firmware {

namespace {

enum class Type { String, Integer, LongInteger, Number, Boolean };

// One key of the file; the table below is the format (docs/firmware.md
// lists the same keys).
struct Field {
    const char *key;
    Type type;
    void *value;
    int capacity;  // strings: bytes with the NUL
    double min, max;
    const char *capacityName = nullptr;  // the capacity of a string, or the one max is
};

constexpr int kMaxFields = 40;

int fields(DaemonConfig &c, Field *out)
{
    const double big = 1e12;
    const Field table[] = {
        {"source", Type::String, c.source, sizeof(c.source), 0, 0, "kMaxConfigString"},
        {"capture.width", Type::Integer, &c.capture.width, 0, 16, kMaxImageWidth, "kMaxImageWidth"},
        {"capture.height", Type::Integer, &c.capture.height, 0, 16, kMaxImageHeight, "kMaxImageHeight"},
        {"capture.fps", Type::Number, &c.capture.fps, 0, 0.1, 1000},
        {"capture.paced", Type::Boolean, &c.capture.paced, 0, 0, 0},
        {"capture.loop", Type::Boolean, &c.capture.loop, 0, 0, 0},
        {"capture.frame_timeout_ms", Type::Integer, &c.capture.frameTimeoutMs, 0, 1, 60000},
        {"model.camera", Type::String, c.model.camera, sizeof(c.model.camera), 0, 0, "kMaxConfigString"},
        {"model.skeleton", Type::String, c.model.skeleton, sizeof(c.model.skeleton), 0, 0, "kMaxConfigString"},
        {"model.init_frame", Type::Integer, &c.model.initFrame, 0, 0, 1e9},
        {"model.shape", Type::String, c.model.shape, sizeof(c.model.shape), 0, 0, "kMaxConfigString"},
        {"model.basis", Type::String, c.model.basis, sizeof(c.model.basis), 0, 0, "kMaxConfigString"},
        {"model.completion", Type::String, c.model.completion, sizeof(c.model.completion), 0, 0, "kMaxConfigMethod"},
        {"model.adaptive", Type::Boolean, &c.model.adaptive, 0, 0, 0},
        {"model.shrinkage", Type::Number, &c.model.shrinkage, 0, 0, 1},
        {"model.prior_weight", Type::Number, &c.model.priorWeight, 0, 0, big},
        {"model.prior_radius", Type::Number, &c.model.priorRadius, 0, 0, big},
        {"tracker.preset", Type::String, c.tracker.preset, sizeof(c.tracker.preset), 0, 0, "kMaxConfigPreset"},
        {"tracker.features", Type::Integer, &c.tracker.features, 0, 0, kMaxFeaturePoints, "kMaxFeaturePoints"},
        {"tracker.levels", Type::Integer, &c.tracker.levels, 0, 0, kMaxPyramidLevels, "kMaxPyramidLevels"},
        {"tracker.fixed", Type::String, c.tracker.fixed, sizeof(c.tracker.fixed), 0, 0, "kMaxConfigString"},
        {"tracker.recover_on_loss", Type::Boolean, &c.tracker.recoverOnLoss, 0, 0, 0},
        {"tracker.band_pass", Type::Number, &c.tracker.bandPass, 0, 0, 1},
        {"tracker.balance_weight", Type::Number, &c.tracker.balanceWeight, 0, -1, 1000},
        {"tracker.reacquire_interval", Type::Integer, &c.tracker.reacquireInterval, 0, -1, 1000},
        {"tracker.reacquire_period", Type::Integer, &c.tracker.reacquirePeriod, 0, -1, 1000},
        {"output.json", Type::String, c.output.json, sizeof(c.output.json), 0, 0, "kMaxConfigString"},
        {"output.json_pose", Type::Boolean, &c.output.jsonPose, 0, 0, 0},
        {"output.bvh", Type::String, c.output.bvh, sizeof(c.output.bvh), 0, 0, "kMaxConfigString"},
        {"output.bvh_flush_frames", Type::Integer, &c.output.bvhFlushFrames, 0, 1, 1e6},
        {"output.vmc_host", Type::String, c.output.vmcHost, sizeof(c.output.vmcHost), 0, 0, "kMaxConfigHost"},
        {"output.vmc_port", Type::Integer, &c.output.vmcPort, 0, 0, 65535},
        {"output.stats_seconds", Type::Number, &c.output.statsSeconds, 0, 0, 3600},
        {"faults.reopen_min_ms", Type::Integer, &c.faults.reopenMinMs, 0, 1, 600000},
        {"faults.reopen_max_ms", Type::Integer, &c.faults.reopenMaxMs, 0, 1, 600000},
        {"faults.max_residual_grey", Type::Number, &c.faults.maxResidualGrey, 0, 0, 255},
        {"faults.max_root_step_m", Type::Number, &c.faults.maxRootStepM, 0, 0, big},
        {"run.max_frames", Type::LongInteger, &c.maxFrames, 0, 0, big},
    };
    const int n = sizeof(table) / sizeof(table[0]);
    static_assert(sizeof(table) / sizeof(table[0]) <= kMaxFields, "raise kMaxFields");
    for (int i = 0; i < n; ++i) out[i] = table[i];
    return n;
}

const Field *findField(const Field *table, int n, const char *key, int keyLength)
{
    for (int i = 0; i < n; ++i)
        if (static_cast<int>(std::strlen(table[i].key)) == keyLength && std::strncmp(table[i].key, key, keyLength) == 0)
            return &table[i];
    return nullptr;
}

const char *typeName(Type type)
{
    switch (type) {
    case Type::String: return "a string";
    case Type::Integer:
    case Type::LongInteger: return "an integer";
    case Type::Number: return "a number";
    case Type::Boolean: return "true or false";
    }
    return "?";
}

Status storeNumber(const Field &f, double v, const char *where)
{
    if (f.type == Type::Integer || f.type == Type::LongInteger) {
        if (v != std::floor(v)) return Status::error(EINVAL, "%s: '%s' must be an integer", where, f.key);
    }
    if (!(v >= f.min && v <= f.max)) {
        if (f.capacityName != nullptr)
            return Status::error(ERANGE, "%s: '%s' = %g is outside %g..%s = %g", where, f.key, v, f.min,
                                 f.capacityName, f.max);
        return Status::error(ERANGE, "%s: '%s' = %g is outside %g..%g", where, f.key, v, f.min, f.max);
    }
    if (f.type == Type::Integer) *static_cast<int *>(f.value) = static_cast<int>(v);
    else if (f.type == Type::LongInteger) *static_cast<long long *>(f.value) = static_cast<long long>(v);
    else *static_cast<double *>(f.value) = v;
    return Status::ok();
}

Status tooLong(const Field &f, int length, const char *where)
{
    return Status::error(ERANGE, "%s: '%s' is %d bytes, more than %s - 1 = %d", where, f.key, length, f.capacityName,
                         f.capacity - 1);
}

Status storeString(const Field &f, const char *text, int length, const char *where)
{
    if (length >= f.capacity) return tooLong(f, length, where);
    std::memcpy(f.value, text, static_cast<std::size_t>(length));
    static_cast<char *>(f.value)[length] = '\0';
    return Status::ok();
}

Status readValue(const Field &f, const JsonValue &value)
{
    char where[kMaxJsonNameInMessage + 32];
    std::snprintf(where, sizeof(where), "%s:%d:%d", value.document()->name(), value.line(), value.column());
    switch (f.type) {
    case Type::String:
        if (value.isNull()) {
            static_cast<char *>(f.value)[0] = '\0';
            return Status::ok();
        }
        if (!value.isString()) return Status::error(EINVAL, "%s: '%s' must be %s", where, f.key, typeName(f.type));
        if (value.stringLength() >= f.capacity) return tooLong(f, value.stringLength(), where);
        return value.getString(static_cast<char *>(f.value), f.capacity);
    case Type::Boolean:
        if (!value.isBool()) return Status::error(EINVAL, "%s: '%s' must be %s", where, f.key, typeName(f.type));
        *static_cast<bool *>(f.value) = value.boolean();
        return Status::ok();
    default:
        if (!value.isNumber()) return Status::error(EINVAL, "%s: '%s' must be %s", where, f.key, typeName(f.type));
        return storeNumber(f, value.number(), where);
    }
}

// Walks an object, matching "prefix.key" against the table.
Status readObject(const JsonValue &object, const char *prefix, const Field *table, int n)
{
    for (int i = 0; i < object.size(); ++i) {
        const JsonValue key = object.memberKey(i);
        const JsonValue value = object.memberValue(i);
        char name[64] = {};
        char path[128];
        if (key.stringLength() >= static_cast<int>(sizeof(name)) || !key.getString(name, sizeof(name)).isOk())
            return key.fail(EINVAL, "is not a configuration key (docs/firmware.md)");
        std::snprintf(path, sizeof(path), "%s%s%s", prefix, *prefix ? "." : "", name);
        const Field *field = findField(table, n, path, static_cast<int>(std::strlen(path)));
        if (field) {
            ET_TRY(readValue(*field, value));
            continue;
        }
        // A section: some key starts with "path.".
        const std::size_t length = std::strlen(path);
        bool section = false;
        for (int f = 0; f < n && !section; ++f)
            section = std::strncmp(table[f].key, path, length) == 0 && table[f].key[length] == '.';
        if (!section) {
            char where[kMaxJsonNameInMessage + 32];
            std::snprintf(where, sizeof(where), "%s:%d:%d", key.document()->name(), key.line(), key.column());
            return Status::error(EINVAL, "%s: unknown key '%s' (docs/firmware.md lists them)", where, path);
        }
        if (!value.isObject()) return value.fail(EINVAL, "must be an object (section '%s')", path);
        ET_TRY(readObject(value, path, table, n));
    }
    return Status::ok();
}

}  // namespace

Status loadConfigFile(const char *path, DaemonConfig &config)
{
    static JsonDocument document;  // 130 KiB: not on the stack
    ET_TRY(document.loadFile(path));
    const JsonValue root = document.root();
    if (!root.isObject()) return root.fail(EINVAL, "the configuration must be a JSON object");
    Field table[kMaxFields];
    const int n = fields(config, table);
    return readObject(root, "", table, n);
}

Status applyOverride(const char *assignment, DaemonConfig &config)
{
    const char *eq = std::strchr(assignment, '=');
    if (!eq) return Status::error(EINVAL, "--set '%s': expected key=value", assignment);
    Field table[kMaxFields];
    const int n = fields(config, table);
    const Field *f = findField(table, n, assignment, static_cast<int>(eq - assignment));
    if (!f)
        return Status::error(EINVAL, "--set '%s': unknown key '%.*s' (docs/firmware.md lists them)", assignment,
                             static_cast<int>(eq - assignment), assignment);
    const char *text = eq + 1;
    char where[kMaxJsonNameInMessage + 32];
    std::snprintf(where, sizeof(where), "--set %.100s", assignment);
    switch (f->type) {
    case Type::String:
        return storeString(*f, text, static_cast<int>(std::strlen(text)), where);
    case Type::Boolean:
        if (std::strcmp(text, "true") == 0) *static_cast<bool *>(f->value) = true;
        else if (std::strcmp(text, "false") == 0) *static_cast<bool *>(f->value) = false;
        else return Status::error(EINVAL, "%s: '%s' must be true or false", where, f->key);
        return Status::ok();
    default: {
        char *end = nullptr;
        errno = 0;
        const double v = std::strtod(text, &end);
        if (!*text || *end || errno == ERANGE) return Status::error(EINVAL, "%s: '%s' must be %s", where, f->key, typeName(f->type));
        return storeNumber(*f, v, where);
    }
    }
}

Status checkConfig(const DaemonConfig &config)
{
    if (!config.source[0]) return Status::error(EINVAL, "configuration: 'source' is required (v4l2:/dev/video0, libcamera:0 or file:clip.y4m)");
    if (!config.model.camera[0]) return Status::error(EINVAL, "configuration: 'model.camera' is required (camera.json)");
    if (!config.model.skeleton[0]) return Status::error(EINVAL, "configuration: 'model.skeleton' is required (a BVH file)");
    if (config.faults.reopenMinMs > config.faults.reopenMaxMs)
        return Status::error(EINVAL, "configuration: 'faults.reopen_min_ms' = %d exceeds 'faults.reopen_max_ms' = %d",
                             config.faults.reopenMinMs, config.faults.reopenMaxMs);
    return Status::ok();
}

Status formatConfig(const DaemonConfig &config, char *buffer, int capacity)
{
    DaemonConfig copy = config;
    Field table[kMaxFields];
    const int n = fields(copy, table);
    JsonWriter json(buffer, static_cast<std::size_t>(capacity), 2);
    json.beginObject();
    char section[32] = {};
    for (int i = 0; i < n; ++i) {
        const Field &f = table[i];
        const char *dot = std::strchr(f.key, '.');
        const int sectionLength = dot ? static_cast<int>(dot - f.key) : 0;
        if (static_cast<int>(std::strlen(section)) != sectionLength || std::strncmp(section, f.key, sectionLength) != 0) {
            if (section[0]) json.endObject();
            std::snprintf(section, sizeof(section), "%.*s", sectionLength, f.key);
            if (section[0]) {
                json.key(section);
                json.beginObject();
            }
        }
        json.key(dot ? dot + 1 : f.key);
        switch (f.type) {
        case Type::String: json.string(static_cast<const char *>(f.value)); break;
        case Type::Integer: json.integer(*static_cast<const int *>(f.value)); break;
        case Type::LongInteger: json.integer(*static_cast<const long long *>(f.value)); break;
        case Type::Number: json.number(*static_cast<const double *>(f.value)); break;
        case Type::Boolean: json.boolean(*static_cast<const bool *>(f.value)); break;
        }
    }
    if (section[0]) json.endObject();
    json.endObject();
    return json.status("configuration");
}

}  // namespace eigentrack::firmware
