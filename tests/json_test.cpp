#include "eigentrack/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>

#include "test_data.hpp"

using namespace eigentrack;

namespace {

// A JsonDocument is large; tests keep one on the heap.
struct Parsed {
    std::unique_ptr<JsonDocument> document = std::make_unique<JsonDocument>();
    Status status;
    JsonValue root() const { return document->root(); }
};

Parsed parse(const std::string &text)
{
    Parsed p;
    p.status = p.document->parse(text.data(), text.size(), "t.json");
    return p;
}

std::string errorOf(const std::string &text)
{
    const Parsed p = parse(text);
    return p.status.isOk() ? std::string("<ok>") : std::string(p.status.message());
}

}  // namespace

TEST(Json, ParsesEveryKindOfValue)
{
    const Parsed p = parse(R"({"n": -12.5e1, "zero": -0, "int": 320, "small": 2.5E-3,
        "s": "a\"b\\c\/d\b\f\n\r\t", "yes": true, "no": false, "nothing": null,
        "list": [1, [2, []], {}], "empty": {}})");
    ASSERT_TRUE(p.status.isOk()) << p.status.message();
    const JsonValue root = p.root();
    ASSERT_TRUE(root.isObject());
    EXPECT_EQ(root.size(), 10);
    EXPECT_EQ(root.member("n").number(), -125.0);
    EXPECT_TRUE(std::signbit(root.member("zero").number()));
    EXPECT_EQ(root.member("int").number(), 320.0);
    EXPECT_EQ(root.member("small").number(), 2.5e-3);
    char s[32];
    ASSERT_TRUE(root.member("s").getString(s, sizeof(s)).isOk());
    EXPECT_STREQ(s, "a\"b\\c/d\b\f\n\r\t");
    EXPECT_EQ(root.member("s").stringLength(), 12);
    EXPECT_TRUE(root.member("yes").isBool() && root.member("yes").boolean());
    EXPECT_TRUE(root.member("no").isBool() && !root.member("no").boolean());
    EXPECT_TRUE(root.member("nothing").isNull());
    const JsonValue list = root.member("list");
    ASSERT_EQ(list.size(), 3);
    EXPECT_EQ(list[0].number(), 1.0);
    EXPECT_EQ(list[1][0].number(), 2.0);
    EXPECT_TRUE(list[1][1].isArray());
    EXPECT_EQ(list[1][1].size(), 0);
    EXPECT_TRUE(list[2].isObject());
    EXPECT_FALSE(list[3].exists());
    EXPECT_FALSE(list[-1].exists());
    EXPECT_TRUE(root.member("empty").isObject());
    EXPECT_FALSE(root.member("missing").exists());
    EXPECT_TRUE(root.memberKey(9).equals("empty"));
    char path[32];
    root.memberKey(9).path(path, sizeof(path));
    EXPECT_STREQ(path, "empty");
    list[1][0].path(path, sizeof(path));
    EXPECT_STREQ(path, "list[1][0]");
    EXPECT_TRUE(root.memberValue(8).isArray());
}

TEST(Json, DecodesUnicodeEscapesToUtf8)
{
    const Parsed p = parse(R"(["\u00e9\u20AC\ud83d\ude00", "\u0041x", {"\u0061b": 7}])");
    ASSERT_TRUE(p.status.isOk()) << p.status.message();
    char s[16];
    ASSERT_TRUE(p.root()[0].getString(s, sizeof(s)).isOk());
    EXPECT_STREQ(s, "\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80");
    EXPECT_EQ(p.root()[0].stringLength(), 9);
    EXPECT_TRUE(p.root()[1].equals("Ax"));
    EXPECT_FALSE(p.root()[1].equals("A"));
    EXPECT_FALSE(p.root()[1].equals("Axy"));
    EXPECT_EQ(p.root()[2].member("ab").number(), 7.0);  // keys compare decoded
}

TEST(Json, AcceptsByteOrderMarkAndCrLf)
{
    const Parsed p = parse("\xEF\xBB\xBF{\r\n\"a\": 1\r\n}\r\n");
    ASSERT_TRUE(p.status.isOk()) << p.status.message();
    EXPECT_EQ(p.root().member("a").line(), 2);
    EXPECT_EQ(p.root().member("a").column(), 6);
}

TEST(Json, GrammarErrorsNameTheExactPlace)
{
    EXPECT_EQ(errorOf("[1, 2,]"), "t.json:1:6: trailing comma in array");
    EXPECT_EQ(errorOf("{\n  \"a\": 1,\n}"), "t.json:2:9: trailing comma in object");
    EXPECT_EQ(errorOf("{\r\n\"a\": 1,\r\n}"), "t.json:2:7: trailing comma in object");
    EXPECT_EQ(errorOf("{\"a\" 1}"), "t.json:1:6: expected ':' after the object key, found '1'");
    EXPECT_EQ(errorOf("{\"a\": 1 \"b\": 2}"), "t.json:1:9: expected ',' or '}' in object, found '\"'");
    EXPECT_EQ(errorOf("[1 2]"), "t.json:1:4: expected ',' or ']' in array, found '2'");
    EXPECT_EQ(errorOf("{1: 2}"), "t.json:1:2: expected a string key in object, found '1'");
    EXPECT_EQ(errorOf("[\"ab\\qc\"]"), "t.json:1:5: invalid escape '\\' followed by 'q' in string");
    EXPECT_EQ(errorOf("[\"\\u12G4\"]"), "t.json:1:3: invalid \\u escape (expected 4 hex digits)");
    EXPECT_EQ(errorOf("[\"\\u12\"]"), "t.json:1:3: invalid \\u escape (expected 4 hex digits)");
    EXPECT_EQ(errorOf("[\"x\\ud800y\"]"), "t.json:1:4: unpaired UTF-16 surrogate \\uD800 in string");
    EXPECT_EQ(errorOf("[\"\\udc00\"]"), "t.json:1:3: unpaired UTF-16 surrogate \\uDC00 in string");
    EXPECT_EQ(errorOf("[\"a\\u0000\"]"), "t.json:1:4: \\u0000 is not allowed in strings");
    EXPECT_EQ(errorOf("{\"a\": \"abc"), "t.json:1:7: unterminated string");
    EXPECT_EQ(errorOf("[\n  \"abc\n\"]"), "t.json:2:3: unterminated string");
    EXPECT_EQ(errorOf("[\"abc\\"), "t.json:1:2: unterminated string");
    EXPECT_EQ(errorOf("[\"a\tb\"]"), "t.json:1:4: unescaped control character 0x09 in string");
    EXPECT_EQ(errorOf("[01]"), "t.json:1:2: numbers must not have leading zeros");
    EXPECT_EQ(errorOf("[1, -01]"), "t.json:1:5: numbers must not have leading zeros");
    EXPECT_EQ(errorOf("[-]"), "t.json:1:3: expected a digit after '-'");
    EXPECT_EQ(errorOf("-"), "t.json:1:2: expected a digit after '-'");
    EXPECT_EQ(errorOf("[1.]"), "t.json:1:4: expected a digit after '.'");
    EXPECT_EQ(errorOf("[1e]"), "t.json:1:4: expected a digit in the exponent");
    EXPECT_EQ(errorOf("[1e+]"), "t.json:1:5: expected a digit in the exponent");
    EXPECT_EQ(errorOf("[.5]"), "t.json:1:2: expected a value, found '.'");
    EXPECT_EQ(errorOf("[+1]"), "t.json:1:2: expected a value, found '+'");
    EXPECT_EQ(errorOf("[0x1F]"), "t.json:1:3: expected ',' or ']' in array, found 'x'");
    EXPECT_EQ(errorOf("[1e400]"), "t.json:1:2: number is out of the range of a double");
    EXPECT_EQ(errorOf("[tru]"), "t.json:1:2: invalid literal (expected 'true')");
    EXPECT_EQ(errorOf("[nul"), "t.json:1:2: invalid literal (expected 'null')");
    EXPECT_EQ(errorOf("[NaN]"), "t.json:1:2: expected a value, found 'N'");
    EXPECT_EQ(errorOf("[1, 2"), "t.json:1:6: unexpected end of the input in the array opened at 1:1");
    EXPECT_EQ(errorOf("[1,"), "t.json:1:4: expected a value, found the end of the input");
    EXPECT_EQ(errorOf("{\"a\":1,\"a\":2}"), "t.json:1:8: duplicate key (first given at 1:2)");
    EXPECT_EQ(errorOf(""), "t.json:1:1: expected a JSON value, found an empty document");
    EXPECT_EQ(errorOf("  \n "), "t.json:2:2: expected a JSON value, found an empty document");
    EXPECT_EQ(errorOf("{} x"), "t.json:1:4: unexpected 'x' after the JSON value");
    EXPECT_EQ(errorOf("[1] [2]"), "t.json:1:5: unexpected '[' after the JSON value");
    EXPECT_EQ(errorOf(std::string("[1,\0]", 5)), "t.json:1:4: expected a value, found byte 0x00");
}

TEST(Json, NumbersFollowTheGrammarExactly)
{
    const Parsed p = parse("[0, -0.0, 1E2, 1e-2, 0.1, 123456789012345678, 4.9406564584124654e-324, 1e-400]");
    ASSERT_TRUE(p.status.isOk()) << p.status.message();
    EXPECT_EQ(p.root()[2].number(), 100.0);
    EXPECT_EQ(p.root()[3].number(), 0.01);
    EXPECT_EQ(p.root()[4].number(), 0.1);
    EXPECT_EQ(p.root()[5].number(), 123456789012345678.0);
    EXPECT_EQ(p.root()[6].number(), 4.9406564584124654e-324);
    EXPECT_EQ(p.root()[7].number(), 0.0);  // underflow reads as zero, as strtod has it
}

TEST(Json, NestingIsLimitedByKMaxJsonDepth)
{
    const std::string deepest = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
    EXPECT_TRUE(parse(deepest).status.isOk());
    const std::string tooDeep = std::string(kMaxJsonDepth + 1, '[') + std::string(kMaxJsonDepth + 1, ']');
    EXPECT_EQ(errorOf(tooDeep), "t.json:1:" + std::to_string(kMaxJsonDepth + 1) +
                                    ": arrays and objects nested deeper than kMaxJsonDepth = " +
                                    std::to_string(kMaxJsonDepth));
    // The depth also bounds a value's path.
    const std::string objects = [] {
        std::string s;
        for (int i = 0; i < kMaxJsonDepth; ++i) s += "{\"k\":";
        s += "1";
        for (int i = 0; i < kMaxJsonDepth; ++i) s += "}";
        return s;
    }();
    const Parsed p = parse(objects);
    ASSERT_TRUE(p.status.isOk()) << p.status.message();
    JsonValue v = p.root();
    for (int i = 0; i < kMaxJsonDepth; ++i) v = v.member("k");
    char path[256];
    v.path(path, sizeof(path));
    EXPECT_EQ(std::strlen(path), static_cast<std::size_t>(2 * kMaxJsonDepth - 1));
}

TEST(Json, TokenPoolOverflowNamesTheCapacity)
{
    // An array of n numbers is n + 1 tokens; element k starts at column 2k.
    auto array = [](int n) {
        std::string s = "[";
        for (int i = 0; i < n; ++i) s += i ? ",0" : "0";
        return s + "]";
    };
    EXPECT_TRUE(parse(array(kMaxJsonTokens - 1)).status.isOk());
    const Parsed p = parse(array(kMaxJsonTokens));
    EXPECT_EQ(p.status.code(), -ERANGE);
    EXPECT_EQ(std::string(p.status.message()), "t.json:1:" + std::to_string(2 * kMaxJsonTokens) +
                                                   ": more than kMaxJsonTokens = " +
                                                   std::to_string(kMaxJsonTokens) + " values and keys");
    EXPECT_FALSE(p.root().exists());  // a failed parse leaves nothing to navigate
}

TEST(Json, FilesLargerThanKMaxJsonBytesAreRefused)
{
    const std::string dir = test::makeTempDir("json");
    const std::string big = test::writeFile(dir + "/big.json", "[" + std::string(2 * 1024 * 1024, ' ') + "]");
    auto document = std::make_unique<JsonDocument>();
    const Status s = document->loadFile(big.c_str());
    EXPECT_EQ(s.code(), -ERANGE);
    EXPECT_EQ(std::string(s.message()),
              big + ": file is larger than kMaxJsonBytes = " + std::to_string(kMaxJsonBytes) + " bytes");

    const std::string full = test::writeFile(dir + "/full.json", "[" + std::string(kMaxJsonBytes - 2, ' ') + "]");
    EXPECT_TRUE(document->loadFile(full.c_str()).isOk());
    const std::string over = test::writeFile(dir + "/over.json", "[" + std::string(kMaxJsonBytes - 1, ' ') + "]");
    EXPECT_EQ(document->loadFile(over.c_str()).code(), -ERANGE);

    const Status missing = document->loadFile((dir + "/none.json").c_str());
    EXPECT_EQ(missing.code(), -ENOENT);
    EXPECT_NE(std::string(missing.message()).find("none.json: cannot open"), std::string::npos);

    const std::string text(kMaxJsonBytes + 1, ' ');
    EXPECT_EQ(std::string(document->parse(text.data(), text.size(), "mem").message()),
              "mem: text is larger than kMaxJsonBytes = " + std::to_string(kMaxJsonBytes) + " bytes");
}

TEST(Json, LongFileNamesKeepTheirEnd)
{
    const std::string name = std::string(300, 'd') + "/camera.json";
    auto document = std::make_unique<JsonDocument>();
    const Status s = document->parse("[", 1, name.c_str());
    const std::string message = s.message();
    EXPECT_EQ(message.substr(0, 3), "...");
    EXPECT_NE(message.find("dd/camera.json:1:2: expected a value"), std::string::npos);
}

TEST(Json, TypedGettersReportPathAndPlace)
{
    const Parsed p = parse("{\n  \"fx\": \"x\",\n  \"segments\": [{\"radius\": 1}, {\"radius\": -1, \"name\": \"abcd\"}],\n"
                           "  \"w\": 2.5, \"flag\": 1, \"v\": [1, 2]\n}");
    ASSERT_TRUE(p.status.isOk()) << p.status.message();
    const JsonValue root = p.root();
    double x = 0;
    EXPECT_EQ(std::string(root.member("fx").getNumber(x).message()), "t.json:2:9: 'fx' must be a number");

    const JsonValue radius = root.member("segments")[1].member("radius");
    char path[64];
    radius.path(path, sizeof(path));
    EXPECT_STREQ(path, "segments[1].radius");
    EXPECT_EQ(std::string(radius.fail(EINVAL, "must be positive").message()),
              "t.json:3:42: 'segments[1].radius' must be positive");
    EXPECT_EQ(std::string(radius.getNumber(x, 0, 10).message()),
              "t.json:3:42: 'segments[1].radius' = -1 is outside [0, 10]");
    EXPECT_EQ(radius.getNumber(x, 0, 10).code(), -ERANGE);

    JsonValue missing;
    const Status noFx = root.member("segments")[0].require("fx", missing);
    EXPECT_EQ(std::string(noFx.message()), "t.json:3:16: missing 'segments[0].fx'");
    EXPECT_FALSE(missing.exists());
    EXPECT_EQ(std::string(root.require("height", missing).message()), "t.json:1:1: missing 'height'");
    EXPECT_TRUE(root.require("w", missing).isOk());

    int n = 0;
    EXPECT_EQ(std::string(root.member("w").getInteger(n, 0, 9).message()), "t.json:4:8: 'w' must be an integer");
    EXPECT_EQ(std::string(root.member("flag").getInteger(n, 2, 9).message()),
              "t.json:4:21: 'flag' = 1 is outside 2..9");
    EXPECT_TRUE(root.member("flag").getInteger(n, 0, 9).isOk());
    EXPECT_EQ(n, 1);
    bool flag = false;
    EXPECT_EQ(std::string(root.member("flag").getBool(flag).message()), "t.json:4:21: 'flag' must be true or false");

    char small[4];
    const JsonValue name = root.member("segments")[1].member("name");
    EXPECT_EQ(std::string(name.getString(small, sizeof(small)).message()),
              "t.json:3:54: 'segments[1].name' is longer than 3 bytes");
    char fits[5];
    EXPECT_TRUE(name.getString(fits, sizeof(fits)).isOk());
    EXPECT_STREQ(fits, "abcd");
    EXPECT_EQ(std::string(root.member("w").getString(fits, sizeof(fits)).message()),
              "t.json:4:8: 'w' must be a string");

    double v[3];
    EXPECT_EQ(std::string(root.member("v").getNumbers(v, 3).message()),
              "t.json:4:29: 'v' must be an array of 3 numbers");
    EXPECT_TRUE(root.member("v").getNumbers(v, 2).isOk());
    EXPECT_EQ(v[1], 2.0);
    EXPECT_EQ(std::string(root.fail(EINVAL, "is wrong").message()), "t.json:1:1: is wrong");
}

TEST(JsonWriter, WritesCompactAndIndentedLayouts)
{
    char buffer[256];
    JsonWriter compact(buffer, sizeof(buffer));
    compact.beginObject();
    compact.key("frame");
    compact.integer(12);
    compact.key("observed");
    compact.beginArray();
    compact.string("Hips");
    compact.string("a\"b\\\n\x01");
    compact.endArray();
    compact.key("ok");
    compact.boolean(true);
    compact.key("none");
    compact.null();
    compact.endObject();
    ASSERT_TRUE(compact.status("log").isOk());
    EXPECT_STREQ(buffer, R"({"frame":12,"observed":["Hips","a\"b\\\n\u0001"],"ok":true,"none":null})");
    EXPECT_EQ(compact.length(), std::strlen(buffer));

    JsonWriter pretty(buffer, sizeof(buffer), 2);
    pretty.beginObject();
    pretty.key("a");
    pretty.number(0.5);
    pretty.key("m");
    pretty.beginArray(true);
    const double row[2] = {1, -2};
    pretty.numbers(row, 2);
    pretty.numbers(row, 2);
    pretty.endArray();
    pretty.key("list");
    pretty.beginArray();
    pretty.beginObject(true);
    pretty.key("x");
    pretty.integer(1);
    pretty.key("y");
    pretty.integer(2);
    pretty.endObject();
    pretty.endArray();
    pretty.key("empty");
    pretty.beginObject();
    pretty.endObject();
    pretty.endObject();
    ASSERT_TRUE(pretty.status("p").isOk());
    EXPECT_STREQ(buffer, "{\n  \"a\": 0.5,\n  \"m\": [[1, -2], [1, -2]],\n  \"list\": [\n    {\"x\": 1, \"y\": 2}\n  ],\n"
                         "  \"empty\": {}\n}");
}

TEST(JsonWriter, NumbersReadBackExactly)
{
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> uniform(-1e3, 1e3);
    double values[64] = {0.1, 1.0 / 3.0, 1e-300, -0.0, 4.9406564584124654e-324, 1.7976931348623157e308, 320, 159.5};
    for (int i = 8; i < 64; ++i) values[i] = uniform(random) * std::pow(10.0, (i % 9) - 4);
    char buffer[4096];
    JsonWriter writer(buffer, sizeof(buffer));
    writer.numbers(values, 64);
    ASSERT_TRUE(writer.status("n").isOk());
    EXPECT_NE(std::string(buffer).find("[0.1,0.3333333333333333,1e-300,-0,"), std::string::npos);
    const Parsed p = parse(buffer);
    ASSERT_TRUE(p.status.isOk()) << p.status.message();
    for (int i = 0; i < 64; ++i) {
        const double back = p.root()[i].number();
        EXPECT_EQ(std::signbit(back), std::signbit(values[i]));
        EXPECT_EQ(back, values[i]) << i;
    }
}

TEST(JsonWriter, ReportsOverflowNonFiniteAndMisuse)
{
    char small[8];
    JsonWriter full(small, sizeof(small));
    full.beginArray();
    full.string("too long");
    full.endArray();
    EXPECT_EQ(full.status("log.jsonl").code(), -ERANGE);
    EXPECT_STREQ(full.status("log.jsonl").message(), "log.jsonl: JSON text does not fit in its 8-byte buffer");
    EXPECT_LT(std::strlen(small), sizeof(small));

    char buffer[64];
    JsonWriter nan(buffer, sizeof(buffer));
    nan.beginArray();
    nan.number(std::nan(""));
    nan.endArray();
    EXPECT_STREQ(nan.status("c.json").message(), "c.json: cannot write a non-finite number as JSON");

    JsonWriter keyInArray(buffer, sizeof(buffer));
    keyInArray.beginArray();
    keyInArray.key("a");
    EXPECT_FALSE(keyInArray.isOk());

    JsonWriter valueWithoutKey(buffer, sizeof(buffer));
    valueWithoutKey.beginObject();
    valueWithoutKey.integer(1);
    EXPECT_FALSE(valueWithoutKey.isOk());

    JsonWriter unclosed(buffer, sizeof(buffer));
    unclosed.beginObject();
    EXPECT_TRUE(unclosed.isOk());
    EXPECT_STREQ(unclosed.status("x").message(), "x: JSON writer calls do not form one JSON value");

    JsonWriter twoValues(buffer, sizeof(buffer));
    twoValues.integer(1);
    twoValues.integer(2);
    EXPECT_FALSE(twoValues.isOk());

    JsonWriter mismatched(buffer, sizeof(buffer));
    mismatched.beginArray();
    mismatched.endObject();
    EXPECT_FALSE(mismatched.isOk());
}

TEST(JsonWriter, WritesFiles)
{
    const std::string dir = test::makeTempDir("jsonw");
    const std::string path = dir + "/a.json";
    ASSERT_TRUE(writeTextFile(path.c_str(), "[1]\n", 4).isOk());
    auto document = std::make_unique<JsonDocument>();
    ASSERT_TRUE(document->loadFile(path.c_str()).isOk());
    EXPECT_EQ(document->root()[0].number(), 1.0);
    const Status s = writeTextFile((dir + "/no/such/dir.json").c_str(), "[]", 2);
    EXPECT_FALSE(s.isOk());
    EXPECT_NE(std::string(s.message()).find("dir.json: cannot create"), std::string::npos);
}
