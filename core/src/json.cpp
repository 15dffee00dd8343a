#include "eigentrack/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace eigentrack {

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isWhitespace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

int hexValue(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

// The four hex digits at p (which has at least `available` bytes), or -1.
long hex4(const char *p, int available)
{
    if (available < 4) return -1;
    long value = 0;
    for (int i = 0; i < 4; ++i) {
        const int h = hexValue(p[i]);
        if (h < 0) return -1;
        value = value * 16 + h;
    }
    return value;
}

int utf8Length(long codePoint)
{
    return codePoint < 0x80 ? 1 : codePoint < 0x800 ? 2 : codePoint < 0x10000 ? 3 : 4;
}

int encodeUtf8(long cp, char *out)
{
    if (cp < 0x80) {
        out[0] = static_cast<char>(cp);
        return 1;
    }
    if (cp < 0x800) {
        out[0] = static_cast<char>(0xC0 | (cp >> 6));
        out[1] = static_cast<char>(0x80 | (cp & 0x3F));
        return 2;
    }
    if (cp < 0x10000) {
        out[0] = static_cast<char>(0xE0 | (cp >> 12));
        out[1] = static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out[2] = static_cast<char>(0x80 | (cp & 0x3F));
        return 3;
    }
    out[0] = static_cast<char>(0xF0 | (cp >> 18));
    out[1] = static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out[2] = static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out[3] = static_cast<char>(0x80 | (cp & 0x3F));
    return 4;
}

// Bytes of the well-formed UTF-8 sequence (RFC 3629: no overlong forms, no
// surrogates, nothing past U+10FFFF) that starts at the non-ASCII byte p,
// or 0. p is NUL-terminated, so the look-ahead stops at its end.
int wellFormedUtf8Length(const char *p)
{
    const auto *b = reinterpret_cast<const unsigned char *>(p);
    int length = 0;
    unsigned low = 0x80, high = 0xBF;  // the range of the second byte
    if (b[0] >= 0xC2 && b[0] <= 0xDF) length = 2;
    else if (b[0] == 0xE0) length = 3, low = 0xA0;
    else if (b[0] == 0xED) length = 3, high = 0x9F;
    else if (b[0] >= 0xE1 && b[0] <= 0xEF) length = 3;
    else if (b[0] == 0xF0) length = 4, low = 0x90;
    else if (b[0] == 0xF4) length = 4, high = 0x8F;
    else if (b[0] >= 0xF1 && b[0] <= 0xF3) length = 4;
    else return 0;
    if (b[1] < low || b[1] > high) return 0;
    for (int k = 2; k < length; ++k)
        if (b[k] < 0x80 || b[k] > 0xBF) return 0;
    return length;
}

// Yields the decoded bytes of a string whose escapes the parser has already
// validated, so that comparisons need no buffer.
class StringDecoder {
public:
    StringDecoder(const char *raw, int rawLength) : p_(raw), end_(raw + rawLength) {}

    // The next byte (0..255), or -1 at the end.
    int next()
    {
        if (pendingPosition_ < pendingCount_) return static_cast<unsigned char>(pending_[pendingPosition_++]);
        if (p_ >= end_) return -1;
        if (*p_ != '\\') return static_cast<unsigned char>(*p_++);
        const char e = p_[1];
        p_ += 2;
        switch (e) {
        case 'b': return '\b';
        case 'f': return '\f';
        case 'n': return '\n';
        case 'r': return '\r';
        case 't': return '\t';
        case 'u': break;
        default: return static_cast<unsigned char>(e);  // '"', '\\', '/'
        }
        long cp = hex4(p_, 4);
        p_ += 4;
        if (cp >= 0xD800 && cp <= 0xDBFF) {
            const long low = hex4(p_ + 2, 4);
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
            p_ += 6;
        }
        pendingCount_ = encodeUtf8(cp, pending_);
        pendingPosition_ = 1;
        return static_cast<unsigned char>(pending_[0]);
    }

private:
    const char *p_;
    const char *end_;
    char pending_[4] = {};
    int pendingCount_ = 0;
    int pendingPosition_ = 0;
};

void describeByte(char c, char *out, int capacity)
{
    const unsigned char b = static_cast<unsigned char>(c);
    if (b >= 0x21 && b < 0x7F)
        std::snprintf(out, capacity, "'%c'", c);
    else
        std::snprintf(out, capacity, "byte 0x%02X", b);
}

}  // namespace

// ---------------------------------------------------------------------------
// Parsing

class JsonParser {
public:
    explicit JsonParser(JsonDocument &document)
        : document_(document), text_(document.text_), size_(document.textSize_)
    {
    }

    Status run()
    {
        document_.tokenCount_ = 0;
        if (size_ >= 3 && std::memcmp(text_, "\xEF\xBB\xBF", 3) == 0) position_ = 3;
        skipWhitespace();
        if (position_ == size_) return errorAt(position_, EINVAL, "expected a JSON value, found an empty document");
        ET_TRY(parseValue(-1, 0));
        skipWhitespace();
        if (position_ != size_) {
            char what[16];
            describeByte(text_[position_], what, sizeof(what));
            return errorAt(position_, EINVAL, "unexpected %s after the JSON value", what);
        }
        return Status::ok();
    }

private:
    using Token = JsonDocument::Token;

    Status errorAt(int offset, int code, const char *format, ...) __attribute__((format(printf, 4, 5)))
    {
        char what[kMaxStatusMessage];
        va_list args;
        va_start(args, format);
        std::vsnprintf(what, sizeof(what), format, args);
        va_end(args);
        int line = 0, column = 0;
        document_.location(offset, line, column);
        document_.tokenCount_ = 0;
        return Status::error(code, "%s:%d:%d: %s", document_.name(), line, column, what);
    }

    Status unexpected(const char *expected)
    {
        if (position_ >= size_) return errorAt(position_, EINVAL, "expected %s, found the end of the input", expected);
        char what[16];
        describeByte(text_[position_], what, sizeof(what));
        return errorAt(position_, EINVAL, "expected %s, found %s", expected, what);
    }

    void skipWhitespace()
    {
        while (position_ < size_ && isWhitespace(text_[position_])) ++position_;
    }

    Status newToken(JsonType type, int parent, int &index)
    {
        if (document_.tokenCount_ >= kMaxJsonTokens)
            return errorAt(position_, ERANGE, "more than kMaxJsonTokens = %d values and keys", kMaxJsonTokens);
        index = document_.tokenCount_++;
        Token &token = document_.tokens_[index];
        token = Token();
        token.type = type;
        token.offset = position_;
        token.parent = parent;
        token.end = index + 1;
        return Status::ok();
    }

    Status parseValue(int parent, int depth)
    {
        skipWhitespace();
        if (position_ >= size_) return unexpected("a value");
        const char c = text_[position_];
        int index = -1;
        switch (c) {
        case '{': return parseContainer(parent, depth, true);
        case '[': return parseContainer(parent, depth, false);
        case '"': return parseString(parent, index);
        case 't': return parseLiteral(parent, "true", JsonType::True);
        case 'f': return parseLiteral(parent, "false", JsonType::False);
        case 'n': return parseLiteral(parent, "null", JsonType::Null);
        default:
            if (c == '-' || isDigit(c)) return parseNumber(parent);
            return unexpected("a value");
        }
    }

    Status parseLiteral(int parent, const char *word, JsonType type)
    {
        const int n = static_cast<int>(std::strlen(word));
        if (size_ - position_ < n || std::memcmp(text_ + position_, word, n) != 0)
            return errorAt(position_, EINVAL, "invalid literal (expected '%s')", word);
        int index = -1;
        ET_TRY(newToken(type, parent, index));
        position_ += n;
        return Status::ok();
    }

    Status parseNumber(int parent)
    {
        const int start = position_;
        int p = position_;
        if (text_[p] == '-') {
            ++p;
            if (p >= size_ || !isDigit(text_[p])) return errorAt(p, EINVAL, "expected a digit after '-'");
        }
        if (text_[p] == '0') {
            ++p;
            if (p < size_ && isDigit(text_[p])) return errorAt(start, EINVAL, "numbers must not have leading zeros");
        } else {
            while (p < size_ && isDigit(text_[p])) ++p;
        }
        if (p < size_ && text_[p] == '.') {
            ++p;
            if (p >= size_ || !isDigit(text_[p])) return errorAt(p, EINVAL, "expected a digit after '.'");
            while (p < size_ && isDigit(text_[p])) ++p;
        }
        if (p < size_ && (text_[p] == 'e' || text_[p] == 'E')) {
            ++p;
            if (p < size_ && (text_[p] == '+' || text_[p] == '-')) ++p;
            if (p >= size_ || !isDigit(text_[p])) return errorAt(p, EINVAL, "expected a digit in the exponent");
            while (p < size_ && isDigit(text_[p])) ++p;
        }
        // strtod reads exactly the span once it is cut off (the text is our
        // copy); it is correctly rounded, which the round trip of saved files
        // relies on.
        const char saved = text_[p];
        text_[p] = '\0';
        const double value = std::strtod(text_ + start, nullptr);
        text_[p] = saved;
        if (!std::isfinite(value)) return errorAt(start, ERANGE, "number is out of the range of a double");
        int index = -1;
        ET_TRY(newToken(JsonType::Number, parent, index));
        document_.tokens_[index].number = value;
        position_ = p;
        return Status::ok();
    }

    Status parseString(int parent, int &index)
    {
        const int start = position_;
        int p = start + 1;
        int decoded = 0;
        for (;;) {
            if (p >= size_ || text_[p] == '\n' || text_[p] == '\r')
                return errorAt(start, EINVAL, "unterminated string");
            const unsigned char c = static_cast<unsigned char>(text_[p]);
            if (c == '"') break;
            if (c < 0x20) return errorAt(p, EINVAL, "unescaped control character 0x%02X in string", c);
            if (c >= 0x80) {
                const int n = wellFormedUtf8Length(text_ + p);
                if (n == 0) return errorAt(p, EINVAL, "byte 0x%02X in string is not valid UTF-8", c);
                decoded += n;
                p += n;
                continue;
            }
            if (c != '\\') {
                ++decoded;
                ++p;
                continue;
            }
            if (p + 1 >= size_) return errorAt(start, EINVAL, "unterminated string");
            const char e = text_[p + 1];
            if (std::strchr("\"\\/bfnrt", e) && e != '\0') {
                ++decoded;
                p += 2;
                continue;
            }
            if (e != 'u') {
                char what[16];
                describeByte(e, what, sizeof(what));
                return errorAt(p, EINVAL, "invalid escape '\\' followed by %s in string", what);
            }
            long cp = hex4(text_ + p + 2, size_ - p - 2);
            if (cp < 0) return errorAt(p, EINVAL, "invalid \\u escape (expected 4 hex digits)");
            int length = 6;
            if (cp >= 0xDC00 && cp <= 0xDFFF)
                return errorAt(p, EINVAL, "unpaired UTF-16 surrogate \\u%04lX in string", cp);
            if (cp >= 0xD800 && cp <= 0xDBFF) {
                const int q = p + 6;
                const long low = (q + 1 < size_ && text_[q] == '\\' && text_[q + 1] == 'u')
                                     ? hex4(text_ + q + 2, size_ - q - 2)
                                     : -1;
                if (low < 0xDC00 || low > 0xDFFF)
                    return errorAt(p, EINVAL, "unpaired UTF-16 surrogate \\u%04lX in string", cp);
                cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
                length = 12;
            }
            // Strings reach callers NUL-terminated; an embedded NUL would cut
            // them short without a word.
            if (cp == 0) return errorAt(p, EINVAL, "\\u0000 is not allowed in strings");
            decoded += utf8Length(cp);
            p += length;
        }
        ET_TRY(newToken(JsonType::String, parent, index));
        Token &token = document_.tokens_[index];
        token.string.raw = p - start - 1;
        token.string.decoded = decoded;
        position_ = p + 1;
        return Status::ok();
    }

    bool sameString(int a, int b) const
    {
        const Token &ta = document_.tokens_[a];
        const Token &tb = document_.tokens_[b];
        if (ta.string.decoded != tb.string.decoded) return false;
        StringDecoder da(text_ + ta.offset + 1, ta.string.raw);
        StringDecoder db(text_ + tb.offset + 1, tb.string.raw);
        for (;;) {
            const int x = da.next();
            if (x != db.next()) return false;
            if (x < 0) return true;
        }
    }

    Status parseContainer(int parent, int depth, bool object)
    {
        const char close = object ? '}' : ']';
        const char *kind = object ? "object" : "array";
        if (depth >= kMaxJsonDepth)
            return errorAt(position_, ERANGE, "arrays and objects nested deeper than kMaxJsonDepth = %d",
                           kMaxJsonDepth);
        int index = -1;
        ET_TRY(newToken(object ? JsonType::Object : JsonType::Array, parent, index));
        const int open = position_;
        ++position_;
        skipWhitespace();
        if (position_ < size_ && text_[position_] == close) {
            ++position_;
            document_.tokens_[index].end = document_.tokenCount_;
            return Status::ok();
        }
        for (;;) {
            if (object) {
                skipWhitespace();
                if (position_ >= size_ || text_[position_] != '"') return unexpected("a string key in object");
                int key = -1;
                ET_TRY(parseString(index, key));
                for (int k = index + 1; k < key; k = document_.tokens_[k + 1].end) {
                    if (sameString(k, key)) {
                        const int keyOffset = document_.tokens_[key].offset;
                        int line = 0, column = 0;
                        document_.location(document_.tokens_[k].offset, line, column);
                        return errorAt(keyOffset, EINVAL, "duplicate key (first given at %d:%d)", line, column);
                    }
                }
                skipWhitespace();
                if (position_ >= size_ || text_[position_] != ':') return unexpected("':' after the object key");
                ++position_;
            }
            ET_TRY(parseValue(index, depth + 1));
            ++document_.tokens_[index].count;
            skipWhitespace();
            if (position_ >= size_) {
                int line = 0, column = 0;
                document_.location(open, line, column);
                return errorAt(position_, EINVAL, "unexpected end of the input in the %s opened at %d:%d", kind,
                               line, column);
            }
            const char c = text_[position_];
            if (c == close) {
                ++position_;
                break;
            }
            if (c != ',') {
                char expected[32];
                std::snprintf(expected, sizeof(expected), "',' or '%c' in %s", close, kind);
                return unexpected(expected);
            }
            const int comma = position_;
            ++position_;
            skipWhitespace();
            if (position_ < size_ && text_[position_] == close)
                return errorAt(comma, EINVAL, "trailing comma in %s", kind);
        }
        document_.tokens_[index].end = document_.tokenCount_;
        return Status::ok();
    }

    JsonDocument &document_;
    char *text_;
    int size_;
    int position_ = 0;
};

// ---------------------------------------------------------------------------
// JsonDocument

void JsonDocument::setName(const char *path)
{
    if (!path) path = "<json>";
    const std::size_t n = std::strlen(path);
    const std::size_t room = sizeof(name_) - 1;
    if (n <= room) {
        std::memcpy(name_, path, n + 1);
    } else {
        std::memcpy(name_, "...", 3);
        std::memcpy(name_ + 3, path + n - (room - 3), room - 3 + 1);
    }
}

Status JsonDocument::loadFile(const char *path)
{
    tokenCount_ = 0;
    setName(path);
    std::FILE *file = std::fopen(path, "rb");
    if (!file) return Status::error(errno ? errno : ENOENT, "%s: cannot open: %s", name_, std::strerror(errno));
    const std::size_t n = std::fread(text_, 1, sizeof(text_), file);
    const bool failed = std::ferror(file) != 0;
    std::fclose(file);
    if (failed) return Status::error(EIO, "%s: read error", name_);
    if (n > static_cast<std::size_t>(kMaxJsonBytes))
        return Status::error(ERANGE, "%s: file is larger than kMaxJsonBytes = %d bytes", name_, kMaxJsonBytes);
    textSize_ = static_cast<int>(n);
    text_[textSize_] = '\0';
    return JsonParser(*this).run();
}

Status JsonDocument::parse(const char *text, std::size_t size, const char *name)
{
    tokenCount_ = 0;
    setName(name);
    if (size > static_cast<std::size_t>(kMaxJsonBytes))
        return Status::error(ERANGE, "%s: text is larger than kMaxJsonBytes = %d bytes", name_, kMaxJsonBytes);
    if (size > 0) std::memmove(text_, text, size);
    textSize_ = static_cast<int>(size);
    text_[textSize_] = '\0';
    return JsonParser(*this).run();
}

JsonValue JsonDocument::root() const
{
    return tokenCount_ > 0 ? JsonValue(this, 0) : JsonValue();
}

void JsonDocument::location(int offset, int &line, int &column) const
{
    line = 1;
    int lineStart = 0;
    for (int i = 0; i < offset && i < textSize_; ++i) {
        const bool crlf = text_[i] == '\r' && i + 1 < textSize_ && text_[i + 1] == '\n';
        if (crlf) continue;  // counted at its '\n'
        if (text_[i] == '\n' || text_[i] == '\r') {
            ++line;
            lineStart = i + 1;
        }
    }
    column = offset - lineStart + 1;
}

// ---------------------------------------------------------------------------
// JsonValue

JsonType JsonValue::type() const
{
    return exists() ? document_->tokens_[index_].type : JsonType::Null;
}

int JsonValue::size() const
{
    return isArray() || isObject() ? document_->tokens_[index_].count : 0;
}

JsonValue JsonValue::operator[](int index) const
{
    if (!isArray() || index < 0 || index >= size()) return JsonValue();
    int k = index_ + 1;
    for (int i = 0; i < index; ++i) k = document_->skipValue(k);
    return JsonValue(document_, k);
}

JsonValue JsonValue::memberKey(int index) const
{
    if (!isObject() || index < 0 || index >= size()) return JsonValue();
    int k = index_ + 1;
    for (int i = 0; i < index; ++i) k = document_->skipValue(k + 1);
    return JsonValue(document_, k);
}

JsonValue JsonValue::memberValue(int index) const
{
    const JsonValue key = memberKey(index);
    return key.exists() ? JsonValue(document_, key.index_ + 1) : JsonValue();
}

JsonValue JsonValue::member(const char *key) const
{
    if (!isObject()) return JsonValue();
    int k = index_ + 1;
    for (int i = 0; i < size(); ++i) {
        if (JsonValue(document_, k).equals(key)) return JsonValue(document_, k + 1);
        k = document_->skipValue(k + 1);
    }
    return JsonValue();
}

double JsonValue::number() const
{
    return isNumber() ? document_->tokens_[index_].number : 0.0;
}

int JsonValue::stringLength() const
{
    return isString() ? document_->tokens_[index_].string.decoded : 0;
}

bool JsonValue::equals(const char *text) const
{
    if (!isString()) return false;
    const JsonDocument::Token &token = document_->tokens_[index_];
    StringDecoder decoder(document_->text_ + token.offset + 1, token.string.raw);
    for (const char *p = text;; ++p) {
        const int c = decoder.next();
        if (c < 0) return *p == '\0';
        if (*p == '\0' || static_cast<unsigned char>(*p) != c) return false;
    }
}

int JsonValue::line() const
{
    int line = 0, column = 0;
    if (exists()) document_->location(document_->tokens_[index_].offset, line, column);
    return line;
}

int JsonValue::column() const
{
    int line = 0, column = 0;
    if (exists()) document_->location(document_->tokens_[index_].offset, line, column);
    return column;
}

void JsonValue::path(char *buffer, int capacity) const
{
    if (capacity <= 0) return;
    buffer[0] = '\0';
    if (!exists()) return;
    int chain[kMaxJsonDepth + 1];
    int n = 0;
    for (int k = index_; k > 0 && n < kMaxJsonDepth + 1; k = document_->tokens_[k].parent) chain[n++] = k;
    int length = 0;
    auto append = [&](const char *text) {
        while (*text && length < capacity - 1) buffer[length++] = *text++;
        buffer[length] = '\0';
    };
    for (int i = n - 1; i >= 0; --i) {
        const int k = chain[i];
        const int parent = document_->tokens_[k].parent;
        if (document_->tokens_[parent].type == JsonType::Object) {
            if (length > 0) append(".");
            // k is a member's key or its value; either way the key names it.
            int keyIndex = parent + 1;
            while (keyIndex != k && keyIndex + 1 != k) keyIndex = document_->skipValue(keyIndex + 1);
            const JsonDocument::Token &key = document_->tokens_[keyIndex];
            StringDecoder decoder(document_->text_ + key.offset + 1, key.string.raw);
            char c[2] = {};
            for (int b = decoder.next(); b >= 0; b = decoder.next()) {
                c[0] = static_cast<char>(b);
                append(c);
            }
        } else {
            int position = 0;
            for (int e = parent + 1; e < k; e = document_->skipValue(e)) ++position;
            char index[16];
            std::snprintf(index, sizeof(index), "[%d]", position);
            append(index);
        }
    }
}

Status JsonValue::fail(int code, const char *format, ...) const
{
    char what[kMaxStatusMessage];
    va_list args;
    va_start(args, format);
    std::vsnprintf(what, sizeof(what), format, args);
    va_end(args);
    if (!exists()) return Status::error(code, "(missing value) %s", what);
    char where[kMaxStatusMessage];
    path(where, sizeof(where));
    const char *name = document_->name();
    if (where[0] == '\0') return Status::error(code, "%s:%d:%d: %s", name, line(), column(), what);
    return Status::error(code, "%s:%d:%d: '%s' %s", name, line(), column(), where, what);
}

Status JsonValue::require(const char *key, JsonValue &out) const
{
    out = member(key);
    if (out.exists()) return Status::ok();
    if (!exists()) return Status::error(EINVAL, "missing '%s'", key);
    if (!isObject()) return fail(EINVAL, "must be an object (with '%s')", key);
    char where[kMaxStatusMessage];
    path(where, sizeof(where));
    return Status::error(EINVAL, "%s:%d:%d: missing '%s%s%s'", document_->name(), line(), column(), where,
                         where[0] ? "." : "", key);
}

Status JsonValue::getNumber(double &out) const
{
    if (!isNumber()) return fail(EINVAL, "must be a number");
    out = number();
    return Status::ok();
}

Status JsonValue::getNumber(double &out, double min, double max) const
{
    double value = 0;
    ET_TRY(getNumber(value));
    if (!(value >= min && value <= max)) return fail(ERANGE, "= %.17g is outside [%g, %g]", value, min, max);
    out = value;
    return Status::ok();
}

Status JsonValue::getInteger(int &out, int min, int max) const
{
    double value = 0;
    ET_TRY(getNumber(value));
    if (value != std::floor(value)) return fail(EINVAL, "must be an integer");
    if (value < min || value > max) return fail(ERANGE, "= %.17g is outside %d..%d", value, min, max);
    out = static_cast<int>(value);
    return Status::ok();
}

Status JsonValue::getBool(bool &out) const
{
    if (!isBool()) return fail(EINVAL, "must be true or false");
    out = boolean();
    return Status::ok();
}

Status JsonValue::getString(char *buffer, int capacity) const
{
    if (!isString()) return fail(EINVAL, "must be a string");
    const int length = stringLength();
    if (length >= capacity) return fail(ERANGE, "is longer than %d bytes", capacity - 1);
    const JsonDocument::Token &token = document_->tokens_[index_];
    StringDecoder decoder(document_->text_ + token.offset + 1, token.string.raw);
    int n = 0;
    for (int c = decoder.next(); c >= 0; c = decoder.next()) buffer[n++] = static_cast<char>(c);
    buffer[n] = '\0';
    return Status::ok();
}

Status JsonValue::getNumbers(double *out, int n) const
{
    if (!isArray() || size() != n) return fail(EINVAL, "must be an array of %d numbers", n);
    for (int i = 0; i < n; ++i) ET_TRY((*this)[i].getNumber(out[i]));
    return Status::ok();
}

// ---------------------------------------------------------------------------
// JsonWriter

JsonWriter::JsonWriter(char *buffer, std::size_t capacity, int indent)
    : buffer_(buffer), capacity_(capacity), indent_(indent < 0 ? 0 : indent)
{
    if (capacity_ > 0)
        buffer_[0] = '\0';
    else
        error_ = Error::Overflow;
}

void JsonWriter::fail(Error error)
{
    if (error_ == Error::None) error_ = error;
}

void JsonWriter::append(const char *text, std::size_t n)
{
    if (!isOk()) return;
    if (length_ + n + 1 > capacity_) {
        fail(Error::Overflow);
        return;
    }
    std::memcpy(buffer_ + length_, text, n);
    length_ += n;
    buffer_[length_] = '\0';
}

void JsonWriter::append(const char *text)
{
    append(text, std::strlen(text));
}

void JsonWriter::newline(int depth)
{
    append("\n", 1);
    for (int i = 0; i < depth * indent_; ++i) append(" ", 1);
}

// The comma and line break (or blank) before an entry of the open container.
void JsonWriter::separator()
{
    Level &level = levels_[depth_ - 1];
    if (!level.empty) append(",");
    if (!level.inlined)
        newline(depth_);
    else if (!level.empty && indent_ > 0)
        append(" ");
    level.empty = false;
}

void JsonWriter::beforeValue()
{
    if (depth_ == 0) {
        if (done_) fail(Error::Misuse);
        return;
    }
    if (levels_[depth_ - 1].object) {
        if (!afterKey_) fail(Error::Misuse);
        afterKey_ = false;
        return;
    }
    separator();
}

void JsonWriter::afterValue()
{
    if (depth_ == 0) done_ = true;
}

void JsonWriter::quoted(const char *text)
{
    append("\"", 1);
    for (const char *p = text; *p; ++p) {
        const unsigned char c = static_cast<unsigned char>(*p);
        switch (c) {
        case '"': append("\\\"", 2); break;
        case '\\': append("\\\\", 2); break;
        case '\b': append("\\b", 2); break;
        case '\f': append("\\f", 2); break;
        case '\n': append("\\n", 2); break;
        case '\r': append("\\r", 2); break;
        case '\t': append("\\t", 2); break;
        default:
            if (c < 0x20) {
                char escaped[8];
                std::snprintf(escaped, sizeof(escaped), "\\u%04X", c);
                append(escaped, 6);
            } else if (c < 0x80) {
                append(p, 1);
            } else if (const int n = wellFormedUtf8Length(p)) {
                append(p, static_cast<std::size_t>(n));
                p += n - 1;
            } else {
                append("\\uFFFD", 6);
            }
        }
    }
    append("\"", 1);
}

void JsonWriter::key(const char *name)
{
    if (depth_ == 0 || !levels_[depth_ - 1].object || afterKey_) {
        fail(Error::Misuse);
        return;
    }
    separator();
    quoted(name);
    append(indent_ > 0 ? ": " : ":");
    afterKey_ = true;
}

void JsonWriter::begin(bool object, bool inlined)
{
    beforeValue();
    if (depth_ >= kMaxJsonDepth) {
        fail(Error::Misuse);
        return;
    }
    const bool parentInlined = depth_ > 0 && levels_[depth_ - 1].inlined;
    append(object ? "{" : "[");
    levels_[depth_++] = Level{object, inlined || parentInlined || indent_ == 0, true};
}

void JsonWriter::end(bool object)
{
    if (depth_ == 0 || levels_[depth_ - 1].object != object || afterKey_) {
        fail(Error::Misuse);
        return;
    }
    const Level level = levels_[--depth_];
    if (!level.inlined && !level.empty) newline(depth_);
    append(object ? "}" : "]");
    afterValue();
}

void JsonWriter::beginObject(bool inlined) { begin(true, inlined); }
void JsonWriter::endObject() { end(true); }
void JsonWriter::beginArray(bool inlined) { begin(false, inlined); }
void JsonWriter::endArray() { end(false); }

void JsonWriter::number(double value)
{
    if (!std::isfinite(value)) {
        fail(Error::NonFinite);
        return;
    }
    beforeValue();
    char text[32];
    for (int precision = 15; precision <= 17; ++precision) {
        std::snprintf(text, sizeof(text), "%.*g", precision, value);
        if (std::strtod(text, nullptr) == value) break;
    }
    append(text);
    afterValue();
}

void JsonWriter::integer(long long value)
{
    beforeValue();
    char text[32];
    std::snprintf(text, sizeof(text), "%lld", value);
    append(text);
    afterValue();
}

void JsonWriter::string(const char *text)
{
    beforeValue();
    quoted(text);
    afterValue();
}

void JsonWriter::boolean(bool value)
{
    beforeValue();
    append(value ? "true" : "false");
    afterValue();
}

void JsonWriter::null()
{
    beforeValue();
    append("null");
    afterValue();
}

void JsonWriter::numbers(const double *values, int n)
{
    beginArray(true);
    for (int i = 0; i < n; ++i) number(values[i]);
    endArray();
}

Status JsonWriter::status(const char *what) const
{
    switch (error_) {
    case Error::None: break;
    case Error::Overflow:
        return Status::error(ERANGE, "%s: JSON text does not fit in its %zu-byte buffer", what, capacity_);
    case Error::NonFinite: return Status::error(EINVAL, "%s: cannot write a non-finite number as JSON", what);
    case Error::Misuse: return Status::error(EINVAL, "%s: JSON writer calls do not form one JSON value", what);
    }
    if (!done_ || depth_ != 0)
        return Status::error(EINVAL, "%s: JSON writer calls do not form one JSON value", what);
    return Status::ok();
}

Status JsonWriter::saveAs(const char *path)
{
    ET_TRY(status(path));
    append("\n", 1);
    ET_TRY(status(path));
    return writeTextFile(path, buffer_, length_);
}

Status writeTextFile(const char *path, const char *text, std::size_t size)
{
    std::FILE *file = std::fopen(path, "wb");
    if (!file) return Status::error(errno ? errno : EIO, "%s: cannot create: %s", path, std::strerror(errno));
    const bool written = std::fwrite(text, 1, size, file) == size;
    const int writeErrno = errno;
    const bool closed = std::fclose(file) == 0;
    if (!written) return Status::error(writeErrno ? writeErrno : EIO, "%s: write failed: %s", path, std::strerror(writeErrno));
    if (!closed) return Status::error(errno ? errno : EIO, "%s: write failed: %s", path, std::strerror(errno));
    return Status::ok();
}

}  // namespace eigentrack
