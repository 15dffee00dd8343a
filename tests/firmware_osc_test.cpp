// OSC encoding (what the VMC stream is made of), byte for byte.
#include "eigentrack/firmware/osc.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace eigentrack::firmware;

namespace {

std::vector<int> bytes(const OscWriter &osc)
{
    return std::vector<int>(osc.data(), osc.data() + osc.size());
}

TEST(FirmwareOsc, AMessageIsPaddedBigEndianOsc10)
{
    std::uint8_t buffer[64];
    OscWriter osc(buffer, sizeof(buffer));
    osc.beginMessage("/VMC/Ext/OK", "i");
    osc.argument(std::int32_t{1});
    osc.endMessage();
    ASSERT_TRUE(osc.isOk());
    // "/VMC/Ext/OK\0" (12), ",i\0\0" (4), 00 00 00 01.
    const std::vector<int> expected = {'/', 'V', 'M', 'C', '/', 'E', 'x', 't', '/', 'O', 'K', 0,
                                       ',', 'i', 0,   0,   0,   0,   0,   1};
    EXPECT_EQ(bytes(osc), expected);
}

TEST(FirmwareOsc, StringsAndFloats)
{
    std::uint8_t buffer[64];
    OscWriter osc(buffer, sizeof(buffer));
    osc.beginMessage("/a", "sf");
    osc.argument("Hips");
    osc.argument(1.0f);
    osc.endMessage();
    ASSERT_TRUE(osc.isOk());
    // "/a\0\0", ",sf\0", "Hips\0\0\0\0", 3f 80 00 00.
    const std::vector<int> expected = {'/', 'a', 0, 0, ',', 's', 'f', 0, 'H', 'i', 'p', 's',
                                       0,   0,   0, 0, 0x3f, 0x80, 0,  0};
    EXPECT_EQ(bytes(osc), expected);
}

TEST(FirmwareOsc, ABundleHoldsSizedElements)
{
    std::uint8_t buffer[64];
    OscWriter osc(buffer, sizeof(buffer));
    osc.beginBundle();
    osc.beginMessage("/b", "i");
    osc.argument(std::int32_t{-2});
    osc.endMessage();
    osc.endBundle();
    ASSERT_TRUE(osc.isOk());
    const std::vector<int> expected = {'#', 'b', 'u', 'n', 'd', 'l', 'e', 0, 0, 0, 0, 0, 0, 0, 0, 1,  // time tag 1
                                       0, 0, 0, 12,  // element size
                                       '/', 'b', 0, 0, ',', 'i', 0, 0, 0xff, 0xff, 0xff, 0xfe};
    EXPECT_EQ(bytes(osc), expected);
}

TEST(FirmwareOsc, OverflowAndMisuseAreKept)
{
    std::uint8_t buffer[8];
    OscWriter full(buffer, sizeof(buffer));
    full.beginMessage("/too/long/address", "");
    full.endMessage();
    EXPECT_FALSE(full.isOk());

    std::uint8_t big[64];
    OscWriter wrongType(big, sizeof(big));
    wrongType.beginMessage("/x", "f");
    wrongType.argument(std::int32_t{1});
    EXPECT_FALSE(wrongType.isOk());

    OscWriter missing(big, sizeof(big));
    missing.beginMessage("/x", "ff");
    missing.argument(1.0f);
    missing.endMessage();
    EXPECT_FALSE(missing.isOk());
}

}  // namespace
