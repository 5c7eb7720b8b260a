<?xml version="1.0" encoding="UTF-8"?>
<!-- RSOI's Cyclone DDS defaults, compiled into the transport and applied to every domain it
     creates, under CYCLONEDDS_URI (whose settings win). For large samples (100 000-point clouds
     of 3.5 MB, 1280x768 stereo pairs); small samples are unaffected. Measured in README.md. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <!-- 62 000-byte fragments in datagrams of up to 65 500 bytes: a 3.5 MB cloud is 57
           datagrams instead of 2 600 (Cyclone's default, 1 344-byte fragments in 14 720-byte
           messages, already exceeds an Ethernet MTU, so IP fragments them either way). -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
    <Internal>
      <!-- Room for a whole cloud in the socket buffers, so a burst of fragments is not dropped
           and repaired 100 ms later (NackDelay). `max` asks for it and continues with what the
           kernel allows (net.core.rmem_max / wmem_max); it never fails. -->
      <SocketReceiveBufferSize max="4MB"/>
      <SocketSendBufferSize max="4MB"/>
      <Watermarks>
        <!-- Unacknowledged bytes before a write blocks: a few clouds, not the default 500 kB
             (which made the publisher thread wait for each cloud's acknowledgement). -->
        <WhcHigh>16MB</WhcHigh>
        <WhcHighInit>4MB</WhcHighInit>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
