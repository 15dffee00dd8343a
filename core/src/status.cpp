#include "eigentrack/status.hpp"

#include <cstdio>

namespace eigentrack {

Status Status::error(int code, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    Status s = errorv(code, format, args);
    va_end(args);
    return s;
}

Status Status::errorv(int code, const char *format, va_list args)
{
    Status s;
    s.code_ = code > 0 ? -code : (code < 0 ? code : -EINVAL);
    std::vsnprintf(s.message_, sizeof(s.message_), format, args);
    return s;
}

}  // namespace eigentrack
