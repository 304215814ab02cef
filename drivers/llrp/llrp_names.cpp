#include "drivers/llrp/llrp_constants.hpp"

namespace rfgrasp::drivers::llrp {

std::string_view messageName(std::uint16_t type) {
  switch (type) {
    case msg::kGetReaderCapabilities:
      return "GET_READER_CAPABILITIES";
    case msg::kSetReaderConfig:
      return "SET_READER_CONFIG";
    case msg::kCloseConnectionResponse:
      return "CLOSE_CONNECTION_RESPONSE";
    case msg::kGetReaderCapabilitiesResponse:
      return "GET_READER_CAPABILITIES_RESPONSE";
    case msg::kSetReaderConfigResponse:
      return "SET_READER_CONFIG_RESPONSE";
    case msg::kCloseConnection:
      return "CLOSE_CONNECTION";
    case msg::kAddRospec:
      return "ADD_ROSPEC";
    case msg::kDeleteRospec:
      return "DELETE_ROSPEC";
    case msg::kStartRospec:
      return "START_ROSPEC";
    case msg::kStopRospec:
      return "STOP_ROSPEC";
    case msg::kEnableRospec:
      return "ENABLE_ROSPEC";
    case msg::kAddRospecResponse:
      return "ADD_ROSPEC_RESPONSE";
    case msg::kDeleteRospecResponse:
      return "DELETE_ROSPEC_RESPONSE";
    case msg::kStartRospecResponse:
      return "START_ROSPEC_RESPONSE";
    case msg::kStopRospecResponse:
      return "STOP_ROSPEC_RESPONSE";
    case msg::kEnableRospecResponse:
      return "ENABLE_ROSPEC_RESPONSE";
    case msg::kRoAccessReport:
      return "RO_ACCESS_REPORT";
    case msg::kKeepalive:
      return "KEEPALIVE";
    case msg::kReaderEventNotification:
      return "READER_EVENT_NOTIFICATION";
    case msg::kKeepaliveAck:
      return "KEEPALIVE_ACK";
    case msg::kErrorMessage:
      return "ERROR_MESSAGE";
    case msg::kCustomMessage:
      return "CUSTOM_MESSAGE";
    default:
      return "UNKNOWN";
  }
}

std::string_view statusName(std::uint16_t code) {
  switch (code) {
    case 0:
      return "M_Success";
    case 100:
      return "M_ParameterError";
    case 101:
      return "M_FieldError";
    case 102:
      return "M_UnexpectedParameter";
    case 103:
      return "M_MissingParameter";
    case 104:
      return "M_DuplicateParameter";
    case 105:
      return "M_OverflowParameter";
    case 106:
      return "M_OverflowField";
    case 107:
      return "M_UnknownParameter";
    case 108:
      return "M_UnknownField";
    case 109:
      return "M_UnsupportedMessage";
    case 110:
      return "M_UnsupportedVersion";
    case 111:
      return "M_UnsupportedParameter";
    case 112:
      return "M_UnexpectedMessage";
    case 200:
      return "P_ParameterError";
    case 201:
      return "P_FieldError";
    case 202:
      return "P_UnexpectedParameter";
    case 203:
      return "P_MissingParameter";
    case 204:
      return "P_DuplicateParameter";
    case 205:
      return "P_OverflowParameter";
    case 206:
      return "P_OverflowField";
    case 207:
      return "P_UnknownParameter";
    case 208:
      return "P_UnknownField";
    case 209:
      return "P_UnsupportedParameter";
    case 300:
      return "A_Invalid";
    case 301:
      return "A_OutOfRange";
    case 401:
      return "R_DeviceError";
    default:
      return "unknown status";
  }
}

std::string_view connectionStatusText(std::uint16_t status) {
  switch (status) {
    case connection_status::kSuccess:
      return "connection accepted";
    case connection_status::kReaderConnectionExists:
      return "the reader already holds a connection it initiated";
    case connection_status::kClientConnectionExists:
      return "another client is connected to the reader (close it, e.g. the reader's web UI "
             "or another LLRP application)";
    case connection_status::kOtherReason:
      return "the reader refused the connection for a reason other than an existing one";
    case connection_status::kAnotherConnectionAttempted:
      return "another client attempted to connect";
    default:
      return "unknown connection attempt status";
  }
}

}  // namespace rfgrasp::drivers::llrp
