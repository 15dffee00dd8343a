#pragma once
// A VMC receiver for the tests, written from the OSC 1.0 specification and
// independent of the firmware's encoder: a UDP socket on 127.0.0.1 (port
// chosen by the system) and a decoder of bundles into messages.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace eigentrack::test {

struct OscMessage {
    std::string address;
    std::string tags;  // without the leading ','
    std::vector<std::string> strings;
    std::vector<float> floats;
    std::vector<std::int32_t> ints;
};

struct OscPacket {
    bool bundle = false;
    std::vector<OscMessage> messages;
    bool valid = true;
};

inline std::uint32_t readBigEndian(const std::uint8_t *p)
{
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

// A padded OSC string at data[pos]; advances pos. False when malformed.
inline bool readOscString(const std::uint8_t *data, std::size_t size, std::size_t &pos, std::string &out)
{
    std::size_t end = pos;
    while (end < size && data[end] != 0) ++end;
    if (end >= size) return false;
    out.assign(reinterpret_cast<const char *>(data + pos), end - pos);
    pos = (end + 4) & ~std::size_t(3);
    return pos <= size;
}

inline bool decodeMessage(const std::uint8_t *data, std::size_t size, OscMessage &m)
{
    std::size_t pos = 0;
    std::string tags;
    if (!readOscString(data, size, pos, m.address) || !readOscString(data, size, pos, tags)) return false;
    if (tags.empty() || tags[0] != ',') return false;
    m.tags = tags.substr(1);
    for (char t : m.tags) {
        if (t == 's') {
            std::string s;
            if (!readOscString(data, size, pos, s)) return false;
            m.strings.push_back(s);
        } else if (t == 'f' || t == 'i') {
            if (pos + 4 > size) return false;
            const std::uint32_t bits = readBigEndian(data + pos);
            pos += 4;
            if (t == 'f') {
                float f;
                std::memcpy(&f, &bits, 4);
                m.floats.push_back(f);
            } else {
                m.ints.push_back(static_cast<std::int32_t>(bits));
            }
        } else {
            return false;
        }
    }
    return pos == size;
}

inline OscPacket decodePacket(const std::uint8_t *data, std::size_t size)
{
    OscPacket packet;
    if (size >= 16 && std::memcmp(data, "#bundle\0", 8) == 0) {
        packet.bundle = true;
        std::size_t pos = 16;
        while (pos < size) {
            if (pos + 4 > size) return packet.valid = false, packet;
            const std::uint32_t n = readBigEndian(data + pos);
            pos += 4;
            OscMessage m;
            if (pos + n > size || !decodeMessage(data + pos, n, m)) return packet.valid = false, packet;
            packet.messages.push_back(m);
            pos += n;
        }
        return packet;
    }
    OscMessage m;
    packet.valid = decodeMessage(data, size, m);
    packet.messages.push_back(m);
    return packet;
}

class VmcReceiver {
public:
    VmcReceiver()
    {
        fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
        int buffer = 8 << 20;
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof(buffer));
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        ::bind(fd_, reinterpret_cast<sockaddr *>(&a), sizeof(a));
        socklen_t length = sizeof(a);
        ::getsockname(fd_, reinterpret_cast<sockaddr *>(&a), &length);
        port_ = ntohs(a.sin_port);
    }
    ~VmcReceiver() { ::close(fd_); }
    int port() const { return port_; }

    // Every datagram that arrives until none has for timeoutMs.
    std::vector<OscPacket> receiveAll(int timeoutMs)
    {
        std::vector<OscPacket> packets;
        std::vector<std::uint8_t> buffer(65536);
        for (;;) {
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, timeoutMs) <= 0) return packets;
            const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
            if (n <= 0) return packets;
            packets.push_back(decodePacket(buffer.data(), static_cast<std::size_t>(n)));
        }
    }

private:
    int fd_ = -1;
    int port_ = 0;
};

}  // namespace eigentrack::test
