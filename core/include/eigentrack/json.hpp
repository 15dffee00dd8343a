#pragma once
// A small JSON (RFC 8259) reader and writer without the heap, for the
// configuration files (camera.json, shape.json) and the tracker's JSON-lines
// log.
//
// Reading: JsonDocument holds a copy of the text (≤ kMaxJsonBytes) and a tree
// of at most kMaxJsonTokens values (an object member's key counts as one).
// The whole grammar is checked up front: strings with every escape
// (\uXXXX, surrogate pairs included, becomes UTF-8), numbers exactly as the
// JSON grammar has them (no leading zeros, no lone '-', no "1.", no hex, no
// NaN/Infinity), true/false/null, nesting up to kMaxJsonDepth, duplicate
// keys rejected, strings that are not well-formed UTF-8 rejected (RFC 8259
// §8.1). A UTF-8 byte order mark is skipped. Errors read
// "<file>:<line>:<column>: <what>", lines and columns counted from 1,
// columns in bytes.
//
// Navigation never fails by itself: a missing member or element is a
// JsonValue for which exists() is false, and the typed getters turn any
// mismatch into a Status naming the file, the place and the value's path,
// e.g. "camera.json:3:9: 'fx' must be a number".

#include <cstddef>
#include <cstdint>

#include "eigentrack/capacity.hpp"
#include "eigentrack/status.hpp"

namespace eigentrack {

// Longest file name kept for error messages; a longer path keeps its end.
inline constexpr int kMaxJsonNameInMessage = kMaxStatusMessage / 2;

enum class JsonType : std::uint8_t { Null, False, True, Number, String, Array, Object };

class JsonDocument;

class JsonValue {
public:
    JsonValue() = default;  // a missing value

    bool exists() const { return document_ != nullptr; }
    JsonType type() const;
    bool isNull() const { return exists() && type() == JsonType::Null; }
    bool isBool() const { return exists() && (type() == JsonType::True || type() == JsonType::False); }
    bool isNumber() const { return exists() && type() == JsonType::Number; }
    bool isString() const { return exists() && type() == JsonType::String; }
    bool isArray() const { return exists() && type() == JsonType::Array; }
    bool isObject() const { return exists() && type() == JsonType::Object; }

    // Elements of an array, members of an object, 0 for anything else.
    int size() const;
    // Element i of an array (missing when out of range or not an array).
    JsonValue operator[](int index) const;
    // The value of the member with this key (missing when absent).
    JsonValue member(const char *key) const;
    // Key (a string value) and value of member i of an object.
    JsonValue memberKey(int index) const;
    JsonValue memberValue(int index) const;

    // Raw access without checks: 0 / false / "" for other types.
    double number() const;
    bool boolean() const { return exists() && type() == JsonType::True; }
    // Bytes of a string once its escapes are decoded (no terminating NUL).
    int stringLength() const;
    // True when this is a string equal to text (after decoding escapes).
    bool equals(const char *text) const;

    // Typed access. Each fails with EINVAL (ERANGE for a range or capacity)
    // and "<file>:<line>:<column>: '<path>' must be ..." when the value is
    // missing or of the wrong kind.
    Status getNumber(double &out) const;
    Status getNumber(double &out, double min, double max) const;
    Status getInteger(int &out, int min, int max) const;
    Status getBool(bool &out) const;
    // Decodes into buffer (capacity bytes including the terminating NUL);
    // fails naming the capacity when the string does not fit.
    Status getString(char *buffer, int capacity) const;
    // An array of exactly n numbers.
    Status getNumbers(double *out, int n) const;

    // The member's value, or "<file>:<line>:<column>: missing '<path>.<key>'"
    // placed at this object.
    Status require(const char *key, JsonValue &out) const;

    // A Status placed at this value: "<file>:<line>:<column>: '<path>' "
    // followed by the formatted text (for the root value, no path).
    Status fail(int code, const char *format, ...) const __attribute__((format(printf, 3, 4)));

    int line() const;
    int column() const;
    // Where this value sits in the document, e.g. "segments[2].radius"
    // ("" for the root); truncated to capacity.
    void path(char *buffer, int capacity) const;
    const JsonDocument *document() const { return document_; }

private:
    friend class JsonDocument;
    JsonValue(const JsonDocument *document, int index) : document_(document), index_(index) {}

    const JsonDocument *document_ = nullptr;
    int index_ = -1;
};

// A parsed document. It is large (about kMaxJsonBytes + 32·kMaxJsonTokens
// bytes); values refer into it, so it must outlive them.
class JsonDocument {
public:
    JsonDocument() = default;
    JsonDocument(const JsonDocument &) = delete;
    JsonDocument &operator=(const JsonDocument &) = delete;

    // Reads a whole file and parses it; a file larger than kMaxJsonBytes is
    // an error naming the capacity.
    Status loadFile(const char *path);
    // Parses a copy of text[0, size); name is used in error messages only.
    Status parse(const char *text, std::size_t size, const char *name);

    // The top-level value (missing until a parse succeeded).
    JsonValue root() const;
    const char *name() const { return name_; }
    int tokenCount() const { return tokenCount_; }

    // Line and column (from 1, columns in bytes) of a byte offset.
    void location(int offset, int &line, int &column) const;

private:
    friend class JsonValue;
    friend class JsonParser;

    struct Token {
        JsonType type = JsonType::Null;
        int offset = 0;  // of its first byte (the quote of a string)
        int parent = -1;
        int end = 0;     // index one past its last descendant
        int count = 0;   // elements or members of a container
        struct StringSize {
            int raw;      // bytes between the quotes
            int decoded;  // bytes once the escapes are decoded
        };
        union {
            double number;
            StringSize string;
        };
        Token() : number(0) {}
    };

    void setName(const char *path);
    int skipValue(int index) const { return tokens_[index].end; }

    char name_[kMaxJsonNameInMessage] = {};
    char text_[kMaxJsonBytes + 1] = {};
    int textSize_ = 0;
    Token tokens_[kMaxJsonTokens];
    int tokenCount_ = 0;
};

// Appends JSON text to a caller's buffer, inserting separators itself. A
// block container (with indent > 0) puts each entry on its own line;
// inline containers, and everything inside them, stay on one line. With
// indent == 0 everything is on one line (JSON lines). Numbers are written in
// the shortest form that reads back to the same double. Strings are written
// as UTF-8 (RFC 8259 §8.1): a byte that is not part of a well-formed UTF-8
// sequence (a Latin-1 file name, a token cut short in an error message)
// becomes \uFFFD, so that strict readers accept every line. The first problem
// (buffer full, non-finite number, misplaced call) is kept; status() reports
// it, and the text is then incomplete.
class JsonWriter {
public:
    JsonWriter(char *buffer, std::size_t capacity, int indent = 0);

    void beginObject(bool inlined = false);
    void endObject();
    void beginArray(bool inlined = false);
    void endArray();
    // The key of the next value, inside an object.
    void key(const char *name);

    void number(double value);
    void integer(long long value);
    void string(const char *text);
    void boolean(bool value);
    void null();
    void numbers(const double *values, int n);  // an inline array

    bool isOk() const { return error_ == Error::None; }
    // ok, or an error that names `what` (a file name, say) and the cause.
    Status status(const char *what) const;
    const char *text() const { return buffer_; }
    std::size_t length() const { return length_; }
    // The finished document, with a final newline, written to path.
    Status saveAs(const char *path);

private:
    enum class Error : std::uint8_t { None, Overflow, NonFinite, Misuse };
    struct Level {
        bool object = false;
        bool inlined = false;
        bool empty = true;
    };

    void separator();
    void beforeValue();
    void afterValue();
    void quoted(const char *text);
    void begin(bool object, bool inlined);
    void end(bool object);
    void newline(int depth);
    void append(const char *text, std::size_t n);
    void append(const char *text);
    void fail(Error error);

    char *buffer_;
    std::size_t capacity_;
    std::size_t length_ = 0;
    int indent_;
    int depth_ = 0;
    bool afterKey_ = false;
    bool done_ = false;  // a complete top-level value was written
    Error error_ = Error::None;
    Level levels_[kMaxJsonDepth];
};

// Writes text[0, size) to path, replacing it; errors name the path.
Status writeTextFile(const char *path, const char *text, std::size_t size);

}  // namespace eigentrack
