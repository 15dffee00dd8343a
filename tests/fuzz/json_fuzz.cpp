// The JSON reader on arbitrary bytes, and the JSON writer (the JSON-lines
// encoder of `track` and eigentrackd) on what the reader accepted and on the
// raw bytes as a string (file names and error messages reach the JSON lines
// that way). What the writer produces must read back to the same values
// and be valid UTF-8.

#include <cmath>
#include <cstring>

#include "eigentrack/json.hpp"
#include "fuzz_support.hpp"

using namespace eigentrack;

namespace {

// Indentation and escapes make the written text longer than what was read.
constexpr std::size_t kWrittenCapacity = 16 * kMaxJsonBytes;

// RFC 3629: no overlong forms, no surrogates, nothing beyond U+10FFFF.
bool isValidUtf8(const char *text, std::size_t n)
{
    const auto *p = reinterpret_cast<const unsigned char *>(text);
    for (std::size_t i = 0; i < n;) {
        const unsigned c = p[i];
        int length = 0;
        unsigned low = 0x80, high = 0xBF;
        if (c < 0x80) length = 1;
        else if (c >= 0xC2 && c <= 0xDF) length = 2;
        else if (c == 0xE0) length = 3, low = 0xA0;
        else if (c >= 0xE1 && c <= 0xEC) length = 3;
        else if (c == 0xED) length = 3, high = 0x9F;
        else if (c >= 0xEE && c <= 0xEF) length = 3;
        else if (c == 0xF0) length = 4, low = 0x90;
        else if (c >= 0xF1 && c <= 0xF3) length = 4;
        else if (c == 0xF4) length = 4, high = 0x8F;
        else return false;
        if (i + length > n) return false;
        for (int k = 1; k < length; ++k) {
            const unsigned b = p[i + k];
            if (b < (k == 1 ? low : 0x80) || b > (k == 1 ? high : 0xBF)) return false;
        }
        i += static_cast<std::size_t>(length);
    }
    return true;
}

// Writes value (and everything in it) with the writer.
void write(const JsonValue &value, JsonWriter &out)
{
    static char text[kMaxJsonBytes + 1];
    switch (value.type()) {
    case JsonType::Null: out.null(); return;
    case JsonType::False:
    case JsonType::True: out.boolean(value.boolean()); return;
    case JsonType::Number: out.number(value.number()); return;
    case JsonType::String: {
        const Status status = value.getString(text, sizeof(text));
        FUZZ_CHECK(status.isOk(), "getString: %s", status.message());
        FUZZ_CHECK(std::strlen(text) == static_cast<std::size_t>(value.stringLength()), "string of %zu bytes, %d decoded",
                   std::strlen(text), value.stringLength());
        FUZZ_CHECK(value.equals(text), "a string does not equal its own decoding");
        out.string(text);
        return;
    }
    case JsonType::Array:
        out.beginArray();
        for (int i = 0; i < value.size(); ++i) write(value[i], out);
        FUZZ_CHECK(!value[value.size()].exists(), "element past the end exists");
        out.endArray();
        return;
    case JsonType::Object:
        out.beginObject();
        for (int i = 0; i < value.size(); ++i) {
            const JsonValue key = value.memberKey(i);
            FUZZ_CHECK(key.isString(), "member %d: key is not a string", i);
            const Status status = key.getString(text, sizeof(text));
            FUZZ_CHECK(status.isOk(), "key getString: %s", status.message());
            out.key(text);
            // Keys are unique, so looking the key up finds this member.
            const JsonValue found = value.member(text);
            FUZZ_CHECK(found.exists() && found.line() == value.memberValue(i).line() &&
                           found.column() == value.memberValue(i).column(),
                       "member('%s') is not member %d", text, i);
            write(value.memberValue(i), out);
        }
        out.endObject();
        return;
    }
}

// Same types, numbers bit for bit, strings byte for byte.
void compare(const JsonValue &a, const JsonValue &b)
{
    static char textA[kMaxJsonBytes + 1], textB[kMaxJsonBytes + 1];
    FUZZ_CHECK(a.type() == b.type(), "type %d became %d", static_cast<int>(a.type()), static_cast<int>(b.type()));
    FUZZ_CHECK(a.size() == b.size(), "size %d became %d", a.size(), b.size());
    switch (a.type()) {
    case JsonType::Number: {
        const double x = a.number(), y = b.number();
        FUZZ_CHECK(std::memcmp(&x, &y, sizeof(double)) == 0, "number %.17g became %.17g", x, y);
        return;
    }
    case JsonType::String:
        (void)a.getString(textA, sizeof(textA));
        (void)b.getString(textB, sizeof(textB));
        FUZZ_CHECK(std::strcmp(textA, textB) == 0, "string changed");
        return;
    case JsonType::Array:
        for (int i = 0; i < a.size(); ++i) compare(a[i], b[i]);
        return;
    case JsonType::Object:
        for (int i = 0; i < a.size(); ++i) {
            compare(a.memberKey(i), b.memberKey(i));
            compare(a.memberValue(i), b.memberValue(i));
        }
        return;
    default: return;
    }
}

// Paths and places of every value, for the messages that use them.
void visit(const JsonValue &value, int depth)
{
    FUZZ_CHECK(depth <= kMaxJsonDepth, "depth %d", depth);
    char path[kMaxStatusMessage];
    value.path(path, sizeof(path));
    FUZZ_CHECK(value.line() >= 1 && value.column() >= 1, "value at %d:%d", value.line(), value.column());
    const Status status = value.fail(EINVAL, "is looked at");
    FUZZ_CHECK(status.code() == -EINVAL, "fail() code %d", status.code());
    double number = 0;
    int integer = 0;
    bool flag = false;
    (void)value.getNumber(number, -1e6, 1e6);
    (void)value.getInteger(integer, -1000, 1000);
    (void)value.getBool(flag);
    double three[3];
    (void)value.getNumbers(three, 3);
    char small[8];
    (void)value.getString(small, sizeof(small));
    for (int i = 0; i < value.size(); ++i) {
        if (value.isArray()) visit(value[i], depth + 1);
        else visit(value.memberValue(i), depth + 1);
    }
}

void checkWriterOutput(const JsonWriter &out, const char *what)
{
    const Status status = out.status(what);
    FUZZ_CHECK(status.isOk(), "writer: %s", status.message());
    FUZZ_CHECK(isValidUtf8(out.text(), out.length()), "%s: the writer's output is not valid UTF-8", what);
}

// The raw bytes as one string of a JSON line, as an error message or a
// file name would reach it.
void writeRawString(const std::uint8_t *data, std::size_t size)
{
    static char raw[kMaxJsonBytes + 1];
    static char line[kWrittenCapacity];
    static JsonDocument document;
    const std::size_t n = strnlen(reinterpret_cast<const char *>(data), size < kMaxJsonBytes ? size : kMaxJsonBytes);
    std::memcpy(raw, data, n);
    raw[n] = '\0';
    JsonWriter out(line, sizeof(line));
    out.beginObject(true);
    out.key("event");
    out.string("source_lost");
    out.key("error");
    out.string(raw);
    out.key("names");
    out.beginObject(true);
    out.key(raw);
    out.integer(1);
    out.endObject();
    out.endObject();
    checkWriterOutput(out, "raw string");
    if (out.length() > static_cast<std::size_t>(kMaxJsonBytes)) return;
    const Status parsed = document.parse(out.text(), out.length(), "line");
    FUZZ_CHECK(parsed.isOk(), "the writer's line does not parse: %s", parsed.message());
    // Text that is UTF-8 already comes back unchanged.
    if (isValidUtf8(raw, n)) {
        FUZZ_CHECK(document.root().member("error").equals(raw), "the error string changed");
        FUZZ_CHECK(document.root().member("names").memberKey(0).equals(raw), "the key changed");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static JsonDocument document;
    static JsonDocument again;
    static char written[kWrittenCapacity];

    writeRawString(data, size);

    const Status parsed = document.parse(reinterpret_cast<const char *>(data), size, "fuzz.json");
    if (!parsed) {
        fuzz::checkFailure(parsed);
        FUZZ_CHECK(!document.root().exists(), "a failed parse left a root");
        return 0;
    }
    FUZZ_CHECK(document.tokenCount() >= 1 && document.tokenCount() <= kMaxJsonTokens, "%d tokens",
               document.tokenCount());
    visit(document.root(), 0);

    // Written on one line (JSON lines) or indented (the saved files), then read back.
    JsonWriter out(written, sizeof(written), size % 2 == 0 ? 0 : 2);
    write(document.root(), out);
    checkWriterOutput(out, "document");
    if (out.length() > static_cast<std::size_t>(kMaxJsonBytes)) return 0;
    const Status reparsed = again.parse(out.text(), out.length(), "written.json");
    FUZZ_CHECK(reparsed.isOk(), "written document does not parse: %s", reparsed.message());
    compare(document.root(), again.root());
    return 0;
}
