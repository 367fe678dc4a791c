"""The wire protocol: Zenoh keys, message codecs with a schema version, the session.

Only numpy and zenoh are imported here, so that viewers and users' programs can use it without the
match, MuJoCo or Pinocchio.
"""

from server.wire.codec import SCHEMA_VERSION as SCHEMA_VERSION
from server.wire.codec import StateMessage as StateMessage
from server.wire.codec import decode_json as decode_json
from server.wire.codec import decode_state as decode_state
from server.wire.codec import encode_json as encode_json
from server.wire.codec import encode_state as encode_state
from server.wire.keys import MatchKeys as MatchKeys
from server.wire.keys import check_match_id as check_match_id
from server.wire.session import ZenohConfig as ZenohConfig
from server.wire.session import build_zenoh_config as build_zenoh_config
from server.wire.session import open_session as open_session
