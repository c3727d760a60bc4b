"""CURVE key files in ZeroMQ's zcert format, as sph-keygen (and zmq.auth) writes them.

NAME.key holds the public key, NAME.key_secret both keys. A secret file that group or others
may access is refused with LoosePermissionsError, naming the file (docs/security.md).
"""
import os
import re
import stat

import zmq
import zmq.utils.z85

_FIELD = re.compile(r'^\s*(public-key|secret-key)\s*=\s*"?([^"\s]*)"?\s*$')


class KeyFileError(Exception):
    """A key file that cannot be used; .path names it."""

    def __init__(self, path, message):
        self.path = path
        super().__init__("'%s': %s" % (path, message))


class LoosePermissionsError(KeyFileError):
    """A secret key file open to group or others."""


def _is_key(text):
    if len(text) != 40:
        return False
    try:
        zmq.utils.z85.decode(text)
    except (ValueError, KeyError, TypeError):
        return False
    return True


def _parse(path):
    try:
        with open(path, encoding="ascii", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise KeyFileError(path, e.strerror) from None
    found = {}
    for line in lines:
        m = _FIELD.match(line)
        if m:
            found[m.group(1)] = m.group(2)
    if not _is_key(found.get("public-key", "")):
        raise KeyFileError(path, "no public-key of 40 Z85 characters (not a ZeroMQ certificate?)")
    return found


def read_public(path):
    """The Z85 public key of a certificate file (bytes, as pyzmq's socket options take it)."""
    return _parse(path)["public-key"].encode()


def read_secret(path):
    """(public, secret) Z85 keys from a NAME.key_secret file, refused if its mode is loose."""
    try:
        st = os.stat(path)
    except OSError as e:
        raise KeyFileError(path, e.strerror) from None
    if st.st_mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise LoosePermissionsError(
            path, "secret key file is open to group or others (mode %04o); chmod 600 it"
            % stat.S_IMODE(st.st_mode))
    found = _parse(path)
    secret = found.get("secret-key", "")
    if not _is_key(secret):
        raise KeyFileError(path, "no secret-key of 40 Z85 characters (is this the .key_secret "
                                 "file?)")
    if zmq.curve_public(secret.encode()) != found["public-key"].encode():
        raise KeyFileError(path, "its public-key does not belong to its secret-key")
    return found["public-key"].encode(), secret.encode()


def apply_client_keys(sock, server_public, client_public, client_secret):
    """Before connect: makes sock a CURVE client of the server with that public key."""
    sock.setsockopt(zmq.CURVE_SERVERKEY, server_public)
    sock.setsockopt(zmq.CURVE_PUBLICKEY, client_public)
    sock.setsockopt(zmq.CURVE_SECRETKEY, client_secret)
