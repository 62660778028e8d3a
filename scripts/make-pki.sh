#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A DDS-Security PKI for mocap (docs/security.md): an identity CA, a permissions CA, the governance signed
# by the permissions CA, and per identity a key, a certificate of the identity CA and its permissions (the
# grant of its role, config/security/permissions/ROLE.xml) signed as S/MIME by the permissions CA. For
# tests and a first deployment; docs/security.md says how a real deployment replaces it.
#
#   scripts/make-pki.sh DIR [NAME[=ROLE]]...     default: mocapd sensor viewer operator
#
# ROLE is mocapd, sensor, viewer, operator or bench (NAME alone: ROLE = NAME). The certificate's subject is
# CN=NAME,O=mocap. Existing CAs and identities in DIR are kept, so running it again adds identities.
# Writes DIR/{identity_ca,permissions_ca}.{pem,key}, DIR/governance.p7s and DIR/NAME/{key.pem,cert.pem,
# permissions.xml,permissions.p7s}. Keys are mode 0600.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
templates="$here/config/security"
ca_days=3650
identity_days=825

usage() {
  echo "usage: $0 DIR [NAME[=ROLE]]...  (roles: $(cd "$templates/permissions" && ls ./*.xml | sed 's|^\./||; s|\.xml$||' | tr '\n' ' '))" >&2
  exit 1
}
[ $# -ge 1 ] || usage
case "$1" in -*) usage ;; esac
dir="$1"
shift
[ $# -gt 0 ] || set -- mocapd sensor viewer operator
command -v openssl >/dev/null || { echo "make-pki: openssl is missing (scripts/install-deps.sh)" >&2; exit 2; }

umask 077
mkdir -p "$dir"
cd "$dir"

# A self-signed CA: an EC P-256 key (ECDSA-SHA256, which PKI-DH and Access-Permissions both accept),
# with the key usages given (the permissions CA signs documents itself, so it needs digitalSignature:
# OpenSSL's S/MIME verification refuses a signer without it).
make_ca() {
  local name="$1" subject="$2" usage="$3"
  [ -f "$name.pem" ] && return
  openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
    -days "$ca_days" -subj "$subject" \
    -addext basicConstraints=critical,CA:TRUE -addext "keyUsage=critical,$usage" \
    -keyout "$name.key" -out "$name.pem" 2>/dev/null
  chmod 644 "$name.pem"
  echo "make-pki: $dir/$name.pem"
}

# S/MIME with a text/plain part, signed by the permissions CA: the form Access-Permissions reads.
sign() {
  openssl smime -sign -text -in "$1" -out "$2" -signer permissions_ca.pem -inkey permissions_ca.key
  chmod 644 "$2"
}

# X.509 validity as the permissions' <validity> spells it (UTC).
xml_time() { date -u -d "$1" +%Y-%m-%dT%H:%M:%S; }

make_ca identity_ca "/O=mocap/CN=mocap identity CA" keyCertSign,cRLSign
make_ca permissions_ca "/O=mocap/CN=mocap permissions CA" digitalSignature,keyCertSign,cRLSign
sign "$templates/governance.xml" governance.p7s

for spec in "$@"; do
  name="${spec%%=*}"
  role="${spec#*=}"
  [[ "$name" =~ ^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$ ]] ||
    { echo "make-pki: '$name': a name is letters, digits, '.', '_' and '-'" >&2; exit 1; }
  rules="$templates/permissions/$role.xml"
  [ -f "$rules" ] || { echo "make-pki: '$role' is not a role" >&2; usage; }
  if [ -f "$name/cert.pem" ]; then
    echo "make-pki: $dir/$name exists, kept"
    continue
  fi
  mkdir -p "$name"
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
    -subj "/O=mocap/CN=$name" -keyout "$name/key.pem" -out "$name/request.csr" 2>/dev/null
  printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' >"$name/ext.cnf"
  openssl x509 -req -in "$name/request.csr" -CA identity_ca.pem -CAkey identity_ca.key -set_serial "0x$(openssl rand -hex 16)" \
    -days "$identity_days" -sha256 -extfile "$name/ext.cnf" -out "$name/cert.pem" 2>/dev/null
  rm "$name/request.csr" "$name/ext.cnf"
  chmod 644 "$name/cert.pem"
  # The grant names the subject as Access-Permissions compares it (RFC 2253) and lasts as the certificate.
  subject="$(openssl x509 -in "$name/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
  not_before="$(xml_time "$(openssl x509 -in "$name/cert.pem" -noout -startdate | sed 's/^notBefore=//')")"
  not_after="$(xml_time "$(openssl x509 -in "$name/cert.pem" -noout -enddate | sed 's/^notAfter=//')")"
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo "<!-- Written by scripts/make-pki.sh: identity $name, role $role. -->"
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
    echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    echo "    <grant name=\"$name\">"
    echo "      <subject_name>$subject</subject_name>"
    echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
    sed -e '/^<!--/,/-->$/d' -e 's/^/      /' "$rules"
    echo '      <default>DENY</default>'
    echo '    </grant>'
    echo '  </permissions>'
    echo '</dds>'
  } >"$name/permissions.xml"
  chmod 644 "$name/permissions.xml"
  sign "$name/permissions.xml" "$name/permissions.p7s"
  echo "make-pki: $dir/$name ($subject, role $role, until $not_after)"
done
