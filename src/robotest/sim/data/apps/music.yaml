# Tunes: a music player with a library, a player, playlists and an equaliser.
name: music
title: Tunes
device_class: phone
icon: music
state: {track: 0, playing: false, volume: 50, shuffle: false, liked: 0, eq_on: false, bass: 0, saved_eq: 0}
start: library
templates:
  tabs: &tabs
    id: tabs
    kind: tabbar
    tabs:
      - {text: Library, icon: music, action: {handler: nav.library, lines: 2, goto: library, replace: true}}
      - {text: Playlists, icon: note, action: {handler: nav.playlists, lines: 2, goto: playlists, replace: true}}
      - {text: Settings, icon: settings, action: {handler: nav.settings, lines: 2, goto: settings, replace: true}}
screens:
  - id: library
    title: Library
    enter_lines: 8
    widgets:
      - {id: cast, kind: icon, icon: play, box: [316, 54, 404, 100], action: {lines: 3, goto: cast}}
      - {id: cover, kind: image, icon: music, height: 180}
      - {id: heading, kind: text, text: "Recently added"}
      - id: songs
        kind: list
        rows:
          - {text: Morning Light, subtitle: Aurora Lane, icon: music}
          - {text: Neon Rain, subtitle: The Circuits, icon: music}
          - {text: Slow River, subtitle: Mira, icon: music}
          - {text: Paper Planes, subtitle: Kites, icon: music}
          - {text: Static Heart, subtitle: Volt, icon: music}
          - {text: Long Road, subtitle: Mira, icon: music}
          - {text: Glass City, subtitle: The Circuits, icon: music}
          - {text: Low Tide, subtitle: Aurora Lane, icon: music}
          - {text: Ember, subtitle: Volt, icon: music}
          - {text: North Wind, subtitle: Kites, icon: music}
        row_action: {handler: library.play, lines: 5, set: {track: "item", playing: true}, goto: player}
      - *tabs
  - id: player
    title: Now playing
    back_button: true
    enter_lines: 6
    widgets:
      - {id: art, kind: image, icon: music, height: 360}
      - {id: song, kind: text, text: "Track {track}"}
      - id: play
        kind: button
        text: Play / Pause
        icon: play
        action: {lines: 3, guard: "playing", set: {playing: false}, then_lines: 2, else: {lines: 2, set: {playing: true}}}
      - id: next
        kind: button
        text: Next
        icon: next
        action: {lines: 3, guard: "track < 9", set: {track: "track + 1"}, then_lines: 1, else: {lines: 2, set: {track: 0}}}
      - id: like
        kind: button
        text: Like
        icon: heart
        action: {lines: 2, set: {liked: "liked + 1"}}
        double_action: {lines: 3, set: {liked: 0}}
      - {id: vol, kind: slider, text: Volume, bind: volume, min: 0, max: 100,
         action: {lines: 3, guard: "volume > 80", then_lines: 2, else: {lines: 1}}}
  - id: cast
    title: Cast to
    back_button: true
    enter_lines: 4
    widgets:
      - {id: scanning, kind: text, text: "Looking for speakers"}
      - id: speakers
        kind: list
        rows: [Living room, Kitchen, Bedroom, Car]
        row_action: {handler: cast.pick, lines: 4, guard: "item == 3", then_lines: 2, back: true, else: {lines: 2, back: true}}
  - id: playlists
    title: Playlists
    enter_lines: 5
    widgets:
      - {id: info, kind: text, text: "{liked} liked songs"}
      - {id: new, kind: button, text: New playlist, icon: plus, action: {lines: 3, goto: new_playlist}}
      - id: lists
        kind: list
        rows: [Favourites, Workout, Focus, Road trip, Sleep, Party, Jazz, Classics]
        row_action: {handler: playlists.open, lines: 3, guard: "liked > 0", goto: player, then_lines: 2, else: {lines: 2}}
      - *tabs
  - id: new_playlist
    title: Create playlist?
    modal: true
    enter_lines: 2
    widgets:
      - {id: question, kind: text, text: "Add liked songs to a new list"}
      - {id: create, kind: button, text: Create, action: {lines: 4, guard: "liked > 0", back: true, then_lines: 2, else: {lines: 2, back: true}}}
      - {id: cancel, kind: button, text: Cancel, action: {lines: 1, back: true}}
  - id: settings
    title: Settings
    enter_lines: 5
    widgets:
      - id: shuffle
        kind: switch
        text: Shuffle
        bind: shuffle
        action: {lines: 2, guard: "shuffle", then_lines: 1, else: {lines: 1}}
      - {id: eq, kind: button, text: Equaliser, action: {lines: 2, goto: equaliser}}
      - {id: about, kind: button, text: About, action: {lines: 2, goto: about}}
      - *tabs
  - id: equaliser
    title: Equaliser
    back_button: true
    enter_lines: 6
    widgets:
      - {id: eq_switch, kind: switch, text: Enable equaliser, bind: eq_on, action: {lines: 2}}
      - {id: bass_slider, kind: slider, text: Bass, bind: bass, min: 0, max: 10, action: {lines: 2}}
      - id: save
        kind: button
        text: Save preset
        action: {lines: 4, guard: "eq_on and bass > 0", set: {saved_eq: "bass"}, then_lines: 3, else: {lines: 2}}
      - {id: preset, kind: text, text: "Saved preset: {saved_eq}"}
  - id: about
    title: About
    back_button: true
    enter_lines: 3
    widgets:
      - {id: logo, kind: image, icon: music, height: 240}
      - {id: version, kind: text, text: "Tunes 4.2.1"}
      - {id: licences, kind: text, text: "Open source licences"}
crashes:
  - {id: crash_next_shuffle, screen: player, widget: next, when: "shuffle and track == 9"}
  - {id: crash_eq_max_bass, screen: equaliser, widget: save, when: "eq_on and bass == 10"}
