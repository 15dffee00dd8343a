#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "eigentrack/host/cli.hpp"

namespace {

using eigentrack::host::nameNumber;
using eigentrack::host::numberList;

TEST(NameNumber, SplitsAtTheFirstEqualsSign)
{
    const auto [name, value] = nameNumber("--set", "presmooth_sigma=0.7");
    EXPECT_EQ(name, "presmooth_sigma");
    EXPECT_DOUBLE_EQ(value, 0.7);
    EXPECT_DOUBLE_EQ(nameNumber("--set", "r=-1e-3").second, -1e-3);
}

TEST(NameNumber, RejectsWhatIsNotNameEqualsNumberNamingTheOption)
{
    for (const char *bad : {"r", "r=", "=1", "r=1x", "r=x"}) {
        try {
            nameNumber("--completion-set", bad);
            ADD_FAILURE() << bad << " was accepted";
        } catch (const std::runtime_error &e) {
            EXPECT_EQ(std::string(e.what()), std::string("--completion-set: '") + bad + "' is not NAME=NUMBER");
        }
    }
}

TEST(NumberList, ReadsCommaSeparatedNumbersAndSkipsEmptyItems)
{
    EXPECT_EQ(numberList("gaps", "1,3"), (std::vector<double>{1, 3}));
    EXPECT_EQ(numberList("gaps", "0.5,,2,"), (std::vector<double>{0.5, 2}));
    EXPECT_TRUE(numberList("shrinkage", "").empty());
}

TEST(NumberList, RejectsWhatIsNotANumberAtLeastZeroNamingTheOption)
{
    for (const char *bad : {"1,x", "-1", "1,2e", "nan"}) {
        try {
            numberList("gaps", bad);
            ADD_FAILURE() << bad << " was accepted";
        } catch (const std::runtime_error &e) {
            EXPECT_EQ(std::string(e.what()), std::string("--gaps expects numbers, got '") + bad + "'");
        }
    }
}

}  // namespace
