#pragma once
// One client connection, TCP or WebSocket. Its requests are read and answered in order; one writer
// sends its replies, its stream events and its streams' frames; each stream ticks at its own rate;
// all of it on the connection's strand. Replies and events are never dropped: reading pauses while
// max_queued_bytes of them wait. A stream has at most one frame waiting: a newer one replaces it (a
// drop, seen as a sequence gap), and a connection that stays behind for slow_reader_seconds is closed.

#include <memory>
#include <string>
#include <string_view>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

#include "state.h"

namespace strider::server {

// An error reply of the transport's own, with a null id: {"id":null,"ok":false,"error":{...}}.
std::string error_reply(std::string_view code, std::string_view message);
// The line refusing a TCP client that the server cannot take on, saying why.
inline std::string overloaded_line(std::string_view why) { return error_reply("overloaded", why) + "\n"; }

// Newline-delimited JSON; binary frames are a 0x00 byte, their length (u32, little-endian) and bytes.
boost::asio::awaitable<void> serve_tcp(std::shared_ptr<Server::State> state, boost::asio::ip::tcp::socket socket);

// One request per text message, a reply or event per text message, a binary frame per binary message.
// The HTTP connection upgraded, counted by `connection`.
boost::asio::awaitable<void> serve_websocket(std::shared_ptr<Server::State> state, Connection& connection,
                                             boost::beast::tcp_stream stream,
                                             boost::beast::http::request<boost::beast::http::string_body> request);

}  // namespace strider::server
